#include "error.h"

#include <filesystem>

#include <vulkan/vulkan.hpp>

namespace shadelab {

void checkVk(int result, const char* call, std::source_location where)
{
  if (result == VK_SUCCESS)
    return;
  throw Error(std::string(call) + " failed: " + vk::to_string(static_cast<vk::Result>(result)) + " (" +
              std::filesystem::path(where.file_name()).filename().string() + ":" + std::to_string(where.line()) + ")");
}

}  // namespace shadelab
