// Runs the real shadelab binary, as a user would, and captures what it printed.
#pragma once

#include <string>

namespace shadelab::testing {

struct RunResult {
  int exitCode = -1;
  std::string out, err;
};

// `args` and `env` ("NAME=value ...") are pasted into a shell command line unquoted.
RunResult runShadelab(const std::string& args, const std::string& env = "");

}  // namespace shadelab::testing
