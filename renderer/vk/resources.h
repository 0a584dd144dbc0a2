// Buffers and images with their memory, plus staging upload and readback.
#pragma once

#include <cstring>
#include <new>
#include <optional>
#include <span>
#include <vector>

#include "vk/context.h"

namespace shadelab {

struct Buffer {
  vk::raii::Buffer buffer{nullptr};
  vk::raii::DeviceMemory memory{nullptr};
  vk::DeviceSize size = 0;
  void* mapped = nullptr;  // non-null when the memory is host visible (persistently mapped)
};

enum class MemoryUse {
  Device,    // device local; filled through staging
  Upload,    // host visible and coherent, written by the CPU
  Readback,  // host visible, cached where possible, read by the CPU
};

// Creates a buffer; Upload and Readback memory stays mapped. Throws Error on failure.
Buffer createBuffer(const Context& ctx, vk::DeviceSize size, vk::BufferUsageFlags usage, MemoryUse use);

// Copies bytes into a buffer: directly when mapped, else through a temporary staging buffer.
void uploadBuffer(const Context& ctx, const Buffer& dst, const void* data, vk::DeviceSize size, vk::DeviceSize offset = 0);

// A device-local buffer holding `data`, usable as `usage` (transfer-dst is added).
template <typename T>
Buffer createBufferWith(const Context& ctx, std::span<const T> data, vk::BufferUsageFlags usage)
{
  const vk::DeviceSize bytes = std::max<vk::DeviceSize>(data.size_bytes(), 16);
  Buffer b = createBuffer(ctx, bytes, usage | vk::BufferUsageFlagBits::eTransferDst, MemoryUse::Device);
  if (!data.empty()) uploadBuffer(ctx, b, data.data(), data.size_bytes());
  return b;
}

// Makes the host see a Readback buffer's contents (invalidates when not coherent).
void invalidateForHost(const Context& ctx, const Buffer& b);

struct Image {
  vk::raii::Image image{nullptr};
  vk::raii::DeviceMemory memory{nullptr};
  vk::raii::ImageView view{nullptr};
  vk::Format format{};
  vk::Extent2D extent{};
  uint32_t mipLevels = 1;
};

// Host memory the device writes results into (importHostMemory): aligned and sized to whole
// kHostBlock blocks, and left uninitialised by resize, because the device writes every byte and
// zeroing would touch each page once more. From kHugeBlock on, whole 2 MiB blocks that Linux may
// back with transparent huge pages: touching a page first costs about 2.5 ms per MiB in 4 KiB
// pages on the VMs measured, a tenth of that or less in huge ones (docs/architecture.md).
inline constexpr size_t kHostBlock = size_t(64) << 10;
inline constexpr size_t kHugeBlock = size_t(2) << 20;
void* allocateHostBlocks(size_t bytes);
void freeHostBlocks(void* p, size_t bytes) noexcept;

template <typename T>
struct HostAllocator {
  using value_type = T;
  HostAllocator() = default;
  template <typename U>
  HostAllocator(const HostAllocator<U>&) noexcept
  {
  }
  T* allocate(size_t n) { return static_cast<T*>(allocateHostBlocks(n * sizeof(T))); }
  void deallocate(T* p, size_t n) noexcept { freeHostBlocks(p, n * sizeof(T)); }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args)
  {
    if constexpr (sizeof...(Args) == 0)
      ::new (static_cast<void*>(p)) U;  // default-initialised: no zeroing
    else
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <typename U>
  bool operator==(const HostAllocator<U>&) const noexcept
  {
    return true;
  }
};

template <typename T>
using HostVector = std::vector<T, HostAllocator<T>>;

// Whether the device's memory is the host's (a CPU or integrated device): there, a buffer over
// host memory (importHostMemory) is as fast as one of its own.
bool unifiedMemory(const Context& ctx);

// A buffer over host memory [data, data + size rounded up to whole granules)
// (VK_EXT_external_memory_host), or nullopt when the device cannot import it: no extension, an
// alignment `granule` does not satisfy, or no host-coherent memory type for it. The memory must
// outlive the buffer.
std::optional<Buffer> importHostMemory(const Context& ctx, void* data, vk::DeviceSize size, vk::BufferUsageFlags usage,
                                       vk::DeviceSize granule = kHostBlock);

// A linear colour image over host memory at data (whole rows, no padding), on CPU devices, where
// linear is the device's own layout; nullopt elsewhere, or where the device cannot import it.
// The host reads it in the General layout once the device is done. The memory must outlive it.
// `features`: what the format must support in linear tiling (blending, for an accumulating target).
std::optional<Image> importHostImage(const Context& ctx, void* data, vk::Extent2D extent, vk::Format format,
                                     vk::ImageUsageFlags usage,
                                     vk::FormatFeatureFlags features = vk::FormatFeatureFlagBits::eColorAttachment);

// Device-local memory allocated for `image` and bound to it.
vk::raii::DeviceMemory bindDeviceLocalMemory(const Context& ctx, const vk::raii::Image& image);

// A device-local 2D image with a view over all mip levels. Throws Error on failure.
Image createImage(const Context& ctx, vk::Extent2D extent, vk::Format format, vk::ImageUsageFlags usage,
                  vk::ImageAspectFlags aspect = vk::ImageAspectFlagBits::eColor, uint32_t mipLevels = 1,
                  vk::SampleCountFlagBits samples = vk::SampleCountFlagBits::e1);

// A synchronization2 layout transition of `mipCount` mip levels of `image` from `baseMip` (by
// default every level), every array layer.
void transitionImage(vk::CommandBuffer cmd, vk::Image image, vk::ImageLayout from, vk::ImageLayout to,
                     vk::PipelineStageFlags2 srcStage, vk::AccessFlags2 srcAccess, vk::PipelineStageFlags2 dstStage,
                     vk::AccessFlags2 dstAccess, vk::ImageAspectFlags aspect = vk::ImageAspectFlagBits::eColor,
                     uint32_t baseMip = 0, uint32_t mipCount = VK_REMAINING_MIP_LEVELS);

// Size in bytes of one texel of the colour formats shadelab reads back.
uint32_t texelSize(vk::Format format);

}  // namespace shadelab
