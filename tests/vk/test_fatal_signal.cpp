// The fatal-signal report: a crash (for instance inside a driver's shader compiler, which a
// user's BRDF code can trigger on lavapipe) ends the process with exit code 1 and a message that
// names what was going on, instead of a bare "Segmentation fault".
#include <csignal>
#include <string>

#include <gtest/gtest.h>

#include "vk/fatal_signal.h"

namespace {

void crash(int sig)
{
  shadelab::installFatalSignalReport();
  shadelab::setFatalSignalActivity("rendering with model crash.brdf");
  std::raise(sig);
}

TEST(FatalSignal, SegfaultIsReportedWithTheActivityAndExitsOne)
{
  EXPECT_EXIT(crash(SIGSEGV), ::testing::ExitedWithCode(1),
              "shadelab: error: fatal signal SIGSEGV while rendering with model crash.brdf\\. No output file was completed");
}

TEST(FatalSignal, OtherFatalSignalsToo)
{
  EXPECT_EXIT(crash(SIGBUS), ::testing::ExitedWithCode(1), "fatal signal SIGBUS while");
  EXPECT_EXIT(crash(SIGILL), ::testing::ExitedWithCode(1), "fatal signal SIGILL while");
  EXPECT_EXIT(crash(SIGFPE), ::testing::ExitedWithCode(1), "fatal signal SIGFPE while");
}

TEST(FatalSignal, LongActivitiesAreTruncatedNotOverrun)
{
  EXPECT_EXIT(
    {
      shadelab::installFatalSignalReport();
      shadelab::setFatalSignalActivity(std::string(10000, 'x'));
      std::raise(SIGSEGV);
    },
    ::testing::ExitedWithCode(1), "fatal signal SIGSEGV while x+\\. No output");
}

}  // namespace
