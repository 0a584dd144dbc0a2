// A test with a folder of its own: <temp>/shadelab-<prefix>-<pid>-<test name>, created before each
// test and removed, with whatever the test left in it, after.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

namespace shadelab::testing {

class TempDirTest : public ::testing::Test {
protected:
  explicit TempDirTest(const std::string& prefix)
      : dir(std::filesystem::temp_directory_path() / ("shadelab-" + prefix + "-" + std::to_string(::getpid()) + "-" +
                                                      ::testing::UnitTest::GetInstance()->current_test_info()->name()))
  {
  }
  void SetUp() override { std::filesystem::create_directories(dir); }
  void TearDown() override
  {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  // `name` in the test's folder.
  std::string path(const std::string& name) const { return (dir / name).string(); }

  std::filesystem::path dir;
};

}  // namespace shadelab::testing
