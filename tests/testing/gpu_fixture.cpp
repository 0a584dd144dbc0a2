#include "testing/gpu_fixture.h"

#include <cstdlib>

namespace shadelab::testing {

Context& gpu()
{
  static Context context([] {
    const char* device = std::getenv("SHADELAB_TEST_DEVICE");
    return ContextOptions{.validation = true, .device = device ? device : ""};
  }());
  return context;
}

void GpuTest::SetUp()
{
  ValidationLog& log = gpu().validationLog();
  std::lock_guard lock(log.mutex);
  messagesBefore_ = log.messages.size();
}

void GpuTest::TearDown()
{
  ValidationLog& log = gpu().validationLog();
  std::lock_guard lock(log.mutex);
  for (size_t i = messagesBefore_; i < log.messages.size(); ++i)
    ADD_FAILURE() << "validation: " << log.messages[i];
}

}  // namespace shadelab::testing
