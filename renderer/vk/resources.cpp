#include "vk/resources.h"

#include <sys/mman.h>

#include "error.h"

namespace shadelab {

namespace {
size_t hostBlockFor(size_t bytes) { return bytes >= kHugeBlock ? kHugeBlock : kHostBlock; }
}  // namespace

void* allocateHostBlocks(size_t bytes)
{
  const size_t block = hostBlockFor(bytes), size = (bytes + block - 1) / block * block;
  void* p = ::operator new(size, std::align_val_t(block));
  // Only advice: where the kernel has no huge page free, the range gets small ones.
  if (block == kHugeBlock) madvise(p, size, MADV_HUGEPAGE);
  return p;
}

void freeHostBlocks(void* p, size_t bytes) noexcept { ::operator delete(p, std::align_val_t(hostBlockFor(bytes))); }

bool unifiedMemory(const Context& ctx)
{
  const auto type = ctx.deviceInfo().type;
  return type == vk::PhysicalDeviceType::eCpu || type == vk::PhysicalDeviceType::eIntegratedGpu;
}

Buffer createBuffer(const Context& ctx, vk::DeviceSize size, vk::BufferUsageFlags usage, MemoryUse use)
{
  Buffer b;
  b.size = size;
  b.buffer = vk::raii::Buffer(ctx.device(),
                              vk::BufferCreateInfo{.size = size, .usage = usage, .sharingMode = vk::SharingMode::eExclusive});
  const auto req = b.buffer.getMemoryRequirements();
  using M = vk::MemoryPropertyFlagBits;
  uint32_t type = 0;
  switch (use) {
    case MemoryUse::Device: {
      // CPU and integrated devices share the host's memory: a mappable device-local type takes
      // uploads by memcpy, with no staging copy (and half the first-touched pages).
      const bool unified = unifiedMemory(ctx);
      type = ctx.findMemoryType(req.memoryTypeBits, M::eDeviceLocal, unified ? M::eHostVisible | M::eHostCoherent : M{});
      break;
    }
    case MemoryUse::Upload:
      type = ctx.findMemoryType(req.memoryTypeBits, M::eHostVisible | M::eHostCoherent, M::eDeviceLocal);
      break;
    case MemoryUse::Readback: type = ctx.findMemoryType(req.memoryTypeBits, M::eHostVisible, M::eHostCached); break;
  }
  b.memory = vk::raii::DeviceMemory(ctx.device(), vk::MemoryAllocateInfo{.allocationSize = req.size, .memoryTypeIndex = type});
  b.buffer.bindMemory(*b.memory, 0);
  const vk::MemoryPropertyFlags flags = ctx.memoryTypeFlags(type);
  if (use != MemoryUse::Device || (flags & (M::eHostVisible | M::eHostCoherent)) == (M::eHostVisible | M::eHostCoherent))
    b.mapped = b.memory.mapMemory(0, VK_WHOLE_SIZE);
  return b;
}

namespace {

constexpr auto kHostAllocation = vk::ExternalMemoryHandleTypeFlagBits::eHostAllocationEXT;

vk::DeviceSize whole(vk::DeviceSize size, vk::DeviceSize granule) { return (size + granule - 1) / granule * granule; }

bool importable(const Context& ctx, const void* data, vk::DeviceSize granule)
{
  const vk::DeviceSize align = ctx.hostImportAlignment();
  return align != 0 && granule % align == 0 && reinterpret_cast<uintptr_t>(data) % granule == 0;
}

// Imports [data, data + size) as memory of one of typeBits that the host sees coherently.
std::optional<vk::raii::DeviceMemory> importMemory(const Context& ctx, void* data, vk::DeviceSize size, uint32_t typeBits)
{
  typeBits &= ctx.device().getMemoryHostPointerPropertiesEXT(kHostAllocation, data).memoryTypeBits;
  using M = vk::MemoryPropertyFlagBits;
  for (uint32_t i = 0; i < 32; ++i)
    if ((typeBits & (1u << i)) &&
        (ctx.memoryTypeFlags(i) & (M::eHostVisible | M::eHostCoherent)) == (M::eHostVisible | M::eHostCoherent)) {
      const vk::ImportMemoryHostPointerInfoEXT import{.handleType = kHostAllocation, .pHostPointer = data};
      return vk::raii::DeviceMemory(ctx.device(),
                                    vk::MemoryAllocateInfo{.pNext = &import, .allocationSize = size, .memoryTypeIndex = i});
    }
  return std::nullopt;
}

}  // namespace

std::optional<Buffer> importHostMemory(const Context& ctx, void* data, vk::DeviceSize size, vk::BufferUsageFlags usage,
                                       vk::DeviceSize granule)
{
  if (!importable(ctx, data, granule)) return std::nullopt;
  size = whole(size, granule);  // the allocator owns whole granules
  const vk::ExternalMemoryBufferCreateInfo external{.handleTypes = kHostAllocation};
  Buffer b;
  b.size = size;
  b.buffer = vk::raii::Buffer(
    ctx.device(),
    vk::BufferCreateInfo{.pNext = &external, .size = size, .usage = usage, .sharingMode = vk::SharingMode::eExclusive});
  auto memory = importMemory(ctx, data, size, b.buffer.getMemoryRequirements().memoryTypeBits);
  if (!memory) return std::nullopt;
  b.memory = std::move(*memory);
  b.buffer.bindMemory(*b.memory, 0);
  b.mapped = data;
  return b;
}

std::optional<Image> importHostImage(const Context& ctx, void* data, vk::Extent2D extent, vk::Format format,
                                     vk::ImageUsageFlags usage, vk::FormatFeatureFlags features)
{
  // Linear tiling is a CPU device's own layout; a GPU would draw into it slowly.
  if (ctx.deviceInfo().type != vk::PhysicalDeviceType::eCpu || !importable(ctx, data, kHostBlock) ||
      (ctx.physicalDevice().getFormatProperties(format).linearTilingFeatures & features) != features)
    return std::nullopt;
  const vk::PhysicalDeviceExternalImageFormatInfo externalInfo{.handleType = kHostAllocation};
  const vk::PhysicalDeviceImageFormatInfo2 formatInfo{
    .pNext = &externalInfo, .format = format, .type = vk::ImageType::e2D, .tiling = vk::ImageTiling::eLinear, .usage = usage};
  try {
    const auto props =
      ctx.physicalDevice().getImageFormatProperties2<vk::ImageFormatProperties2, vk::ExternalImageFormatProperties>(formatInfo);
    if (!(props.get<vk::ExternalImageFormatProperties>().externalMemoryProperties.externalMemoryFeatures &
          vk::ExternalMemoryFeatureFlagBits::eImportable))
      return std::nullopt;
  } catch (const vk::SystemError&) {
    return std::nullopt;  // not as a linear, importable image of this usage
  }
  const vk::ExternalMemoryImageCreateInfo external{.handleTypes = kHostAllocation};
  Image img;
  img.format = format;
  img.extent = extent;
  img.image = vk::raii::Image(ctx.device(), vk::ImageCreateInfo{.pNext = &external,
                                                                .imageType = vk::ImageType::e2D,
                                                                .format = format,
                                                                .extent = {extent.width, extent.height, 1},
                                                                .mipLevels = 1,
                                                                .arrayLayers = 1,
                                                                .samples = vk::SampleCountFlagBits::e1,
                                                                .tiling = vk::ImageTiling::eLinear,
                                                                .usage = usage,
                                                                .sharingMode = vk::SharingMode::eExclusive,
                                                                .initialLayout = vk::ImageLayout::eUndefined});
  // The host reads the rows as one packed array.
  const vk::SubresourceLayout layout = img.image.getSubresourceLayout({vk::ImageAspectFlagBits::eColor, 0, 0});
  const vk::DeviceSize rowBytes = vk::DeviceSize(extent.width) * texelSize(format);
  const auto req = img.image.getMemoryRequirements();
  const vk::DeviceSize size = whole(rowBytes * extent.height, kHostBlock);
  if (layout.offset != 0 || layout.rowPitch != rowBytes || req.size > size) return std::nullopt;
  auto memory = importMemory(ctx, data, size, req.memoryTypeBits);
  if (!memory) return std::nullopt;
  img.memory = std::move(*memory);
  img.image.bindMemory(*img.memory, 0);
  img.view =
    vk::raii::ImageView(ctx.device(), vk::ImageViewCreateInfo{.image = *img.image,
                                                              .viewType = vk::ImageViewType::e2D,
                                                              .format = format,
                                                              .subresourceRange = {.aspectMask = vk::ImageAspectFlagBits::eColor,
                                                                                   .baseMipLevel = 0,
                                                                                   .levelCount = 1,
                                                                                   .baseArrayLayer = 0,
                                                                                   .layerCount = 1}});
  return img;
}

void uploadBuffer(const Context& ctx, const Buffer& dst, const void* data, vk::DeviceSize size, vk::DeviceSize offset)
{
  if (offset + size > dst.size)
    throw Error("uploadBuffer: " + std::to_string(size) + " bytes at " + std::to_string(offset) + " overflow a buffer of " +
                std::to_string(dst.size));
  if (dst.mapped) {
    std::memcpy(static_cast<char*>(dst.mapped) + offset, data, size);
    return;
  }
  Buffer staging = createBuffer(ctx, size, vk::BufferUsageFlagBits::eTransferSrc, MemoryUse::Upload);
  std::memcpy(staging.mapped, data, size);
  ctx.submitAndWait([&](vk::CommandBuffer cmd) {
    cmd.copyBuffer(*staging.buffer, *dst.buffer, vk::BufferCopy{.srcOffset = 0, .dstOffset = offset, .size = size});
  });
}

void invalidateForHost(const Context& ctx, const Buffer& b)
{
  ctx.device().invalidateMappedMemoryRanges(vk::MappedMemoryRange{.memory = *b.memory, .offset = 0, .size = VK_WHOLE_SIZE});
}

vk::raii::DeviceMemory bindDeviceLocalMemory(const Context& ctx, const vk::raii::Image& image)
{
  const auto req = image.getMemoryRequirements();
  vk::raii::DeviceMemory memory(
    ctx.device(),
    vk::MemoryAllocateInfo{.allocationSize = req.size,
                           .memoryTypeIndex = ctx.findMemoryType(req.memoryTypeBits, vk::MemoryPropertyFlagBits::eDeviceLocal)});
  image.bindMemory(*memory, 0);
  return memory;
}

Image createImage(const Context& ctx, vk::Extent2D extent, vk::Format format, vk::ImageUsageFlags usage,
                  vk::ImageAspectFlags aspect, uint32_t mipLevels, vk::SampleCountFlagBits samples)
{
  const uint32_t maxDim = ctx.limits().maxImageDimension2D;
  if (extent.width == 0 || extent.height == 0 || extent.width > maxDim || extent.height > maxDim)
    throw Error("image size " + std::to_string(extent.width) + "x" + std::to_string(extent.height) + " is outside 1.." +
                std::to_string(maxDim) + " (maxImageDimension2D of " + ctx.deviceInfo().name + ")");
  Image img;
  img.format = format;
  img.extent = extent;
  img.mipLevels = mipLevels;
  img.image = vk::raii::Image(ctx.device(), vk::ImageCreateInfo{.imageType = vk::ImageType::e2D,
                                                                .format = format,
                                                                .extent = {extent.width, extent.height, 1},
                                                                .mipLevels = mipLevels,
                                                                .arrayLayers = 1,
                                                                .samples = samples,
                                                                .tiling = vk::ImageTiling::eOptimal,
                                                                .usage = usage,
                                                                .sharingMode = vk::SharingMode::eExclusive,
                                                                .initialLayout = vk::ImageLayout::eUndefined});
  img.memory = bindDeviceLocalMemory(ctx, img.image);
  img.view = vk::raii::ImageView(
    ctx.device(), vk::ImageViewCreateInfo{
                    .image = *img.image,
                    .viewType = vk::ImageViewType::e2D,
                    .format = format,
                    .subresourceRange = {
                      .aspectMask = aspect, .baseMipLevel = 0, .levelCount = mipLevels, .baseArrayLayer = 0, .layerCount = 1}});
  return img;
}

void transitionImage(vk::CommandBuffer cmd, vk::Image image, vk::ImageLayout from, vk::ImageLayout to,
                     vk::PipelineStageFlags2 srcStage, vk::AccessFlags2 srcAccess, vk::PipelineStageFlags2 dstStage,
                     vk::AccessFlags2 dstAccess, vk::ImageAspectFlags aspect, uint32_t baseMip, uint32_t mipCount)
{
  const vk::ImageMemoryBarrier2 barrier{.srcStageMask = srcStage,
                                        .srcAccessMask = srcAccess,
                                        .dstStageMask = dstStage,
                                        .dstAccessMask = dstAccess,
                                        .oldLayout = from,
                                        .newLayout = to,
                                        .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                        .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                        .image = image,
                                        .subresourceRange = {.aspectMask = aspect,
                                                             .baseMipLevel = baseMip,
                                                             .levelCount = mipCount,
                                                             .baseArrayLayer = 0,
                                                             .layerCount = VK_REMAINING_ARRAY_LAYERS}};
  cmd.pipelineBarrier2(vk::DependencyInfo{.imageMemoryBarrierCount = 1, .pImageMemoryBarriers = &barrier});
}

uint32_t texelSize(vk::Format format)
{
  switch (format) {
    case vk::Format::eR32G32B32A32Sfloat: return 16;
    case vk::Format::eR16G16B16A16Sfloat:
    case vk::Format::eR32G32Uint: return 8;
    case vk::Format::eR8G8B8A8Unorm:
    case vk::Format::eR8G8B8A8Srgb:
    case vk::Format::eR32Sfloat: return 4;
    default: throw Error("texelSize: unsupported format " + vk::to_string(format));
  }
}

}  // namespace shadelab
