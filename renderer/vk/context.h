// The headless Vulkan context: instance (validation optional), one physical device chosen by type or
// by the user's --device, one queue that does graphics, compute and transfer. No window system.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <stdexcept>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

namespace shadelab {

struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  vk::PhysicalDeviceType type{};
  uint32_t vendorId = 0;
  uint32_t deviceId = 0;
  uint32_t driverVersion = 0;  // vendor-encoded; see driverVersionString
  uint32_t apiVersion = 0;
  std::string driverName, driverInfo;  // VkPhysicalDeviceDriverProperties
  std::string uuid;                    // pipelineCacheUUID-style hex of deviceUUID
  std::string typeString() const;
  std::string apiVersionString() const;
  std::string driverVersionString() const;  // decoded the way the vendor encodes it
};

struct ContextOptions {
  bool validation = false;  // enable VK_LAYER_KHRONOS_validation and a debug messenger
  std::string device;       // "" (best by type), an index, or a substring of the name
  std::string applicationName = "shadelab";
  // How long submitAndWait waits for the device. A shader that never ends (an endless loop in a
  // user's BRDF) cannot be preempted on lavapipe, and a busy device cannot be destroyed, so past
  // this the wait prints why and ends the process with exit code 1 (std::_Exit).
  double gpuTimeoutSeconds = 120.0;
  // Enable VK_EXT_external_memory_host where the device has it (results are copied straight into
  // host vectors, importHostMemory); off, readback goes through a buffer (tests of that path).
  bool hostImport = true;
};

// What the debug messenger saw: warnings and errors, counted and kept for the tests to assert on.
struct ValidationLog {
  std::mutex mutex;
  std::vector<std::string> messages;
  std::atomic<uint32_t> count{0};
  bool echo = true;  // also print each message to stderr
};

class Context {
public:
  // Creates the instance and device. Throws Error: validation requested but the layer missing, no
  // Vulkan device, no device matching options.device, or the chosen device below Vulkan 1.3.
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceInfo& deviceInfo() const { return info_; }
  const vk::PhysicalDeviceLimits& limits() const { return limits_; }
  bool validationEnabled() const { return validation_; }
  ValidationLog& validationLog() { return *log_; }
  // Nanoseconds per timestamp tick, or nullopt when the queue has no timestamps.
  std::optional<double> timestampPeriod() const { return timestampPeriod_; }
  // Whether attachments of one pipeline may blend differently (enabled where the device has it).
  bool independentBlend() const { return independentBlend_; }
  // Whether vertex and fragment shaders may write storage buffers (both features enabled).
  bool graphicsStores() const { return graphicsStores_; }
  // minImportedHostPointerAlignment with VK_EXT_external_memory_host enabled, else 0.
  vk::DeviceSize hostImportAlignment() const { return hostImportAlignment_; }

  const vk::raii::Instance& instance() const { return instance_; }
  const vk::raii::PhysicalDevice& physicalDevice() const { return physicalDevice_; }
  const vk::raii::Device& device() const { return device_; }
  const vk::raii::Queue& queue() const { return queue_; }
  uint32_t queueFamily() const { return queueFamily_; }

  vk::MemoryPropertyFlags memoryTypeFlags(uint32_t type) const { return memoryProperties_.memoryTypes[type].propertyFlags; }
  // Index of a memory type allowed by typeBits with all of `required`; prefers also `preferred`.
  // Throws Error when none fits.
  uint32_t findMemoryType(uint32_t typeBits, vk::MemoryPropertyFlags required, vk::MemoryPropertyFlags preferred = {}) const;

  // Records `record` into a fresh command buffer, submits it and waits for it to finish. Without a
  // `timeout` it waits as waitFor does (ContextOptions::gpuTimeoutSeconds, then the process ends)
  // and returns true. With one it returns false when the device has not finished by then: the work
  // goes on, so nothing it uses may be destroyed and the caller must end the process.
  bool submitAndWait(const std::function<void(vk::CommandBuffer)>& record,
                     std::optional<std::chrono::nanoseconds> timeout = std::nullopt) const;
  // Waits for `fence` with the same timeout.
  void waitFor(const vk::raii::Fence& fence) const;
  // What the device is doing, named in the timeout message and the fatal-signal report
  // (e.g. "rendering with model x.brdf").
  void setActivity(std::string activity) const;

private:
  std::unique_ptr<ValidationLog> log_;  // outlives the messenger that writes into it
  bool validation_ = false;
  double gpuTimeoutSeconds_ = 120.0;
  mutable std::string activity_;
  vk::raii::Context context_;
  vk::raii::Instance instance_{nullptr};
  vk::raii::DebugUtilsMessengerEXT messenger_{nullptr};
  vk::raii::PhysicalDevice physicalDevice_{nullptr};
  DeviceInfo info_;
  vk::PhysicalDeviceLimits limits_{};
  vk::PhysicalDeviceMemoryProperties memoryProperties_{};
  std::optional<double> timestampPeriod_;
  bool independentBlend_ = false;
  bool graphicsStores_ = false;
  uint32_t queueFamily_ = 0;
  vk::DeviceSize hostImportAlignment_ = 0;
  vk::raii::Device device_{nullptr};
  vk::raii::Queue queue_{nullptr};
  vk::raii::CommandPool commandPool_{nullptr};
  vk::raii::Fence fence_{nullptr};
};

// Why shadelab cannot use a device (below Vulkan 1.3 or lacking a required 1.3 feature), or nullopt.
std::optional<std::string> unsupportedReason(const DeviceInfo& device, bool dynamicRendering, bool synchronization2);

// Lists every physical device the loader sees, in enumeration order (the indices --device takes).
std::vector<DeviceInfo> listDevices();

}  // namespace shadelab
