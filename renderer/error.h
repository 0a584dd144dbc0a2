// Errors: one exception type for failures the user must see (bad input, no device, a failed Vulkan
// call), carrying where it happened. The CLI prints what() and exits 1.
#pragma once

#include <source_location>
#include <stdexcept>
#include <string>

namespace shadelab {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// A usage error (bad option value, unknown model): the CLI exits 2.
class UsageError : public Error {
public:
  using Error::Error;
};

// Throws Error("<call> failed: <VkResult> (file:line)") when result is not VK_SUCCESS.
void checkVk(int result, const char* call, std::source_location where = std::source_location::current());

}  // namespace shadelab

#define SHADELAB_VK_CHECK(call) ::shadelab::checkVk(static_cast<int>(call), #call)
