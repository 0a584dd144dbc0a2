#include "vk/context.h"

#include <algorithm>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "error.h"
#include "vk/fatal_signal.h"

namespace shadelab {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL onDebugMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT types,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data, void* user)
{
  auto* log = static_cast<ValidationLog*>(user);
  // Loader chatter (general, info) is not a validation message; warnings and errors of any type are.
  if (severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) return VK_FALSE;
  std::string text = std::string(severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT ? "error" : "warning") + " [" +
                     vk::to_string(vk::DebugUtilsMessageTypeFlagsEXT(types)) + "] " + (data->pMessage ? data->pMessage : "");
  {
    std::lock_guard lock(log->mutex);
    log->messages.push_back(text);
  }
  log->count++;
  if (log->echo) std::fprintf(stderr, "shadelab: validation %s\n", text.c_str());
  return VK_FALSE;
}

int typeRank(vk::PhysicalDeviceType t)
{
  switch (t) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return 0;
    case vk::PhysicalDeviceType::eIntegratedGpu: return 1;
    case vk::PhysicalDeviceType::eVirtualGpu: return 2;
    case vk::PhysicalDeviceType::eCpu: return 3;
    default: return 4;
  }
}

DeviceInfo describe(const vk::raii::PhysicalDevice& pd, uint32_t index)
{
  DeviceInfo info;
  info.index = index;
  const auto chain =
    pd.getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceIDProperties, vk::PhysicalDeviceDriverProperties>();
  const auto& p = chain.get<vk::PhysicalDeviceProperties2>().properties;
  info.name = p.deviceName.data();
  info.type = p.deviceType;
  info.vendorId = p.vendorID;
  info.deviceId = p.deviceID;
  info.driverVersion = p.driverVersion;
  info.apiVersion = p.apiVersion;
  const auto& driver = chain.get<vk::PhysicalDeviceDriverProperties>();
  info.driverName = driver.driverName.data();
  info.driverInfo = driver.driverInfo.data();
  std::ostringstream uuid;
  const auto& id = chain.get<vk::PhysicalDeviceIDProperties>().deviceUUID;
  for (size_t i = 0; i < id.size(); ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) uuid << '-';
    uuid << std::hex << std::setw(2) << std::setfill('0') << int(id[i]);
  }
  info.uuid = uuid.str();
  return info;
}

// --device: an all-digit string is an index, anything else a case-insensitive name substring.
std::optional<uint32_t> chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& selector)
{
  if (devices.empty()) return std::nullopt;
  if (selector.empty()) {
    auto best = std::min_element(devices.begin(), devices.end(),
                                 [](const DeviceInfo& a, const DeviceInfo& b) { return typeRank(a.type) < typeRank(b.type); });
    return best->index;
  }
  if (std::all_of(selector.begin(), selector.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const unsigned long i = std::stoul(selector);
    if (i < devices.size()) return uint32_t(i);
    return std::nullopt;
  }
  auto lower = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
  };
  for (const DeviceInfo& d : devices)
    if (lower(d.name).find(lower(selector)) != std::string::npos) return d.index;
  return std::nullopt;
}

std::string deviceList(const std::vector<DeviceInfo>& devices)
{
  std::string s;
  for (const DeviceInfo& d : devices)
    s += "\n  " + std::to_string(d.index) + ": " + d.name + " (" + d.typeString() + ")";
  return s;
}

}  // namespace

std::string DeviceInfo::typeString() const
{
  switch (type) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return "discrete";
    case vk::PhysicalDeviceType::eIntegratedGpu: return "integrated";
    case vk::PhysicalDeviceType::eVirtualGpu: return "virtual";
    case vk::PhysicalDeviceType::eCpu: return "cpu";
    default: return "other";
  }
}

std::string DeviceInfo::apiVersionString() const
{
  return std::to_string(VK_API_VERSION_MAJOR(apiVersion)) + "." + std::to_string(VK_API_VERSION_MINOR(apiVersion)) + "." +
         std::to_string(VK_API_VERSION_PATCH(apiVersion));
}

std::string DeviceInfo::driverVersionString() const
{
  const uint32_t v = driverVersion;
  if (vendorId == 0x10de)  // NVIDIA: 10.8.8.6 bits
    return std::to_string(v >> 22) + "." + std::to_string((v >> 14) & 0xff) + "." + std::to_string((v >> 6) & 0xff);
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

std::optional<std::string> unsupportedReason(const DeviceInfo& device, bool dynamicRendering, bool synchronization2)
{
  if (device.apiVersion < VK_API_VERSION_1_3)
    return "device " + device.name + " supports Vulkan " + device.apiVersionString() +
           "; shadelab needs Vulkan 1.3 (dynamic rendering, synchronization2)";
  if (!dynamicRendering || !synchronization2)
    return "device " + device.name + " lacks " + (dynamicRendering ? "synchronization2" : "dynamicRendering") +
           ", which shadelab needs";
  return std::nullopt;
}

std::vector<DeviceInfo> listDevices()
{
  vk::raii::Context context;
  vk::ApplicationInfo app{.pApplicationName = "shadelab", .apiVersion = VK_API_VERSION_1_3};
  vk::raii::Instance instance{nullptr};
  try {
    instance = vk::raii::Instance(context, vk::InstanceCreateInfo{.pApplicationInfo = &app});
  } catch (const vk::IncompatibleDriverError&) {
    return {};
  }
  std::vector<DeviceInfo> devices;
  uint32_t i = 0;
  for (const auto& pd : instance.enumeratePhysicalDevices())
    devices.push_back(describe(pd, i++));
  return devices;
}

Context::Context(const ContextOptions& options)
    : log_(std::make_unique<ValidationLog>()), validation_(options.validation), gpuTimeoutSeconds_(options.gpuTimeoutSeconds)
{
  if (context_.enumerateInstanceVersion() < VK_API_VERSION_1_3)
    throw Error("the Vulkan loader supports only Vulkan " +
                std::to_string(VK_API_VERSION_MINOR(context_.enumerateInstanceVersion())) + ".x; shadelab needs 1.3");

  std::vector<const char*> layers, extensions;
  if (validation_) {
    const auto available = context_.enumerateInstanceLayerProperties();
    if (std::none_of(available.begin(), available.end(),
                     [](const vk::LayerProperties& l) { return std::string_view(l.layerName) == kValidationLayer; }))
      throw Error(std::string("--validate: the layer ") + kValidationLayer +
                  " is not installed (Debian: apt-get install vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }

  const vk::DebugUtilsMessengerCreateInfoEXT messengerInfo{
    .messageSeverity = vk::DebugUtilsMessageSeverityFlagBitsEXT::eWarning | vk::DebugUtilsMessageSeverityFlagBitsEXT::eError,
    .messageType = vk::DebugUtilsMessageTypeFlagBitsEXT::eGeneral | vk::DebugUtilsMessageTypeFlagBitsEXT::eValidation |
                   vk::DebugUtilsMessageTypeFlagBitsEXT::ePerformance,
    .pfnUserCallback = &onDebugMessage,
    .pUserData = log_.get(),
  };
  const vk::ApplicationInfo app{.pApplicationName = options.applicationName.c_str(),
                                .applicationVersion = 1,
                                .pEngineName = "shadelab",
                                .engineVersion = 1,
                                .apiVersion = VK_API_VERSION_1_3};
  // Chaining the messenger info also reports problems during vkCreateInstance itself.
  try {
    instance_ = vk::raii::Instance(context_, vk::InstanceCreateInfo{
                                               .pNext = validation_ ? &messengerInfo : nullptr,
                                               .pApplicationInfo = &app,
                                               .enabledLayerCount = uint32_t(layers.size()),
                                               .ppEnabledLayerNames = layers.data(),
                                               .enabledExtensionCount = uint32_t(extensions.size()),
                                               .ppEnabledExtensionNames = extensions.data(),
                                             });
  } catch (const vk::IncompatibleDriverError&) {
    throw Error(
      "no Vulkan device found: the loader found no driver (for a CPU device on Debian: apt-get install mesa-vulkan-drivers)");
  }
  if (validation_) messenger_ = vk::raii::DebugUtilsMessengerEXT(instance_, messengerInfo);

  auto physicalDevices = instance_.enumeratePhysicalDevices();
  std::vector<DeviceInfo> devices;
  for (uint32_t i = 0; i < physicalDevices.size(); ++i)
    devices.push_back(describe(physicalDevices[i], i));
  if (devices.empty()) throw Error("no Vulkan device found (for a CPU device on Debian: apt-get install mesa-vulkan-drivers)");
  const auto chosen = chooseDevice(devices, options.device);
  if (!chosen) throw Error("--device " + options.device + ": no such device; available:" + deviceList(devices));
  physicalDevice_ = std::move(physicalDevices[*chosen]);
  info_ = devices[*chosen];
  limits_ = physicalDevice_.getProperties().limits;
  memoryProperties_ = physicalDevice_.getMemoryProperties();

  const auto families = physicalDevice_.getQueueFamilyProperties();
  const auto want = vk::QueueFlagBits::eGraphics | vk::QueueFlagBits::eCompute;
  auto family = std::find_if(families.begin(), families.end(), [&](const auto& f) { return (f.queueFlags & want) == want; });
  if (family == families.end()) throw Error("device " + info_.name + " has no queue family with graphics and compute");
  queueFamily_ = uint32_t(family - families.begin());
  if (family->timestampValidBits > 0 && limits_.timestampPeriod > 0.0f) timestampPeriod_ = limits_.timestampPeriod;

  const auto features = physicalDevice_.getFeatures2<vk::PhysicalDeviceFeatures2, vk::PhysicalDeviceVulkan13Features>();
  const auto& f13 = features.get<vk::PhysicalDeviceVulkan13Features>();
  if (auto reason = unsupportedReason(info_, f13.dynamicRendering, f13.synchronization2)) throw Error(*reason);

  const float priority = 1.0f;
  const vk::DeviceQueueCreateInfo queueInfo{.queueFamilyIndex = queueFamily_, .queueCount = 1, .pQueuePriorities = &priority};
  // maintenance4 (core in 1.3) lets glslang's LocalSizeId workgroup sizes pass validation.
  vk::PhysicalDeviceVulkan13Features enable13{
    .synchronization2 = VK_TRUE, .dynamicRendering = VK_TRUE, .maintenance4 = f13.maintenance4};
  vk::PhysicalDeviceVulkan12Features enable12{.pNext = &enable13, .scalarBlockLayout = VK_FALSE};
  vk::PhysicalDeviceFeatures2 enable{.pNext = &enable12};
  const auto& f10 = features.get<vk::PhysicalDeviceFeatures2>().features;
  enable.features.samplerAnisotropy = f10.samplerAnisotropy;
  enable.features.independentBlend = f10.independentBlend;
  independentBlend_ = f10.independentBlend;
  // The loop guard of a user model's code reports from the raster stages (shaders/common/loop_guard.glsl).
  enable.features.vertexPipelineStoresAndAtomics = f10.vertexPipelineStoresAndAtomics;
  enable.features.fragmentStoresAndAtomics = f10.fragmentStoresAndAtomics;
  graphicsStores_ = f10.vertexPipelineStoresAndAtomics && f10.fragmentStoresAndAtomics;
  // VK_EXT_external_memory_host lets the device copy a rendered image straight into the host
  // memory the CPU reads (RasterRenderer::render): no staging buffer, no second copy.
  std::vector<const char*> deviceExtensions;
  for (const auto& e : physicalDevice_.enumerateDeviceExtensionProperties())
    if (options.hostImport && std::string_view(e.extensionName) == VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME) {
      deviceExtensions.push_back(VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME);
      hostImportAlignment_ =
        physicalDevice_.getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceExternalMemoryHostPropertiesEXT>()
          .get<vk::PhysicalDeviceExternalMemoryHostPropertiesEXT>()
          .minImportedHostPointerAlignment;
    }
  device_ = vk::raii::Device(physicalDevice_, vk::DeviceCreateInfo{.pNext = &enable,
                                                                   .queueCreateInfoCount = 1,
                                                                   .pQueueCreateInfos = &queueInfo,
                                                                   .enabledExtensionCount = uint32_t(deviceExtensions.size()),
                                                                   .ppEnabledExtensionNames = deviceExtensions.data()});
  queue_ = device_.getQueue(queueFamily_, 0);
  commandPool_ = vk::raii::CommandPool(
    device_,
    vk::CommandPoolCreateInfo{.flags = vk::CommandPoolCreateFlagBits::eResetCommandBuffer, .queueFamilyIndex = queueFamily_});
  fence_ = vk::raii::Fence(device_, vk::FenceCreateInfo{});
}

Context::~Context()
{
  if (*device_) device_.waitIdle();
}

uint32_t Context::findMemoryType(uint32_t typeBits, vk::MemoryPropertyFlags required, vk::MemoryPropertyFlags preferred) const
{
  const vk::PhysicalDeviceMemoryProperties& props = memoryProperties_;
  std::optional<uint32_t> fallback;
  for (uint32_t i = 0; i < props.memoryTypeCount; ++i) {
    if (!(typeBits & (1u << i)) || (props.memoryTypes[i].propertyFlags & required) != required) continue;
    if ((props.memoryTypes[i].propertyFlags & preferred) == preferred) return i;
    if (!fallback) fallback = i;
  }
  if (!fallback) throw Error("device " + info_.name + " has no memory type with " + vk::to_string(required));
  return *fallback;
}

bool Context::submitAndWait(const std::function<void(vk::CommandBuffer)>& record,
                            std::optional<std::chrono::nanoseconds> timeout) const
{
  vk::raii::CommandBuffers buffers(
    device_, vk::CommandBufferAllocateInfo{
               .commandPool = *commandPool_, .level = vk::CommandBufferLevel::ePrimary, .commandBufferCount = 1});
  const vk::CommandBuffer cmd = *buffers[0];
  cmd.begin(vk::CommandBufferBeginInfo{.flags = vk::CommandBufferUsageFlagBits::eOneTimeSubmit});
  record(cmd);
  cmd.end();
  const vk::CommandBufferSubmitInfo cmdInfo{.commandBuffer = cmd};
  queue_.submit2(vk::SubmitInfo2{.commandBufferInfoCount = 1, .pCommandBufferInfos = &cmdInfo}, *fence_);
  if (!timeout)
    waitFor(fence_);
  else if (device_.waitForFences(*fence_, VK_TRUE, uint64_t(std::max<int64_t>(timeout->count(), 0))) == vk::Result::eTimeout) {
    buffers[0].release();  // still pending: freeing it would be an error, and the process ends soon
    return false;
  }
  device_.resetFences(*fence_);
  return true;
}

void Context::waitFor(const vk::raii::Fence& fence) const
{
  const auto timeout = uint64_t(gpuTimeoutSeconds_ * 1e9);
  const vk::Result r = device_.waitForFences(*fence, VK_TRUE, timeout);
  if (r == vk::Result::eTimeout) {
    // Nothing can be destroyed while the device still runs the shader (unwinding would crash or
    // wait forever), so say why and leave now.
    std::fprintf(
      stderr, "shadelab: the device did not finish within %g s%s%s (a shader that never ends, e.g. an endless loop in a BRDF?)\n",
      gpuTimeoutSeconds_, activity_.empty() ? "" : " while ", activity_.c_str());
    std::fflush(stderr);
    std::_Exit(1);
  }
  if (r != vk::Result::eSuccess) throw Error("vkWaitForFences failed: " + vk::to_string(r));
}

void Context::setActivity(std::string activity) const
{
  setFatalSignalActivity(activity);
  activity_ = std::move(activity);
}

}  // namespace shadelab
