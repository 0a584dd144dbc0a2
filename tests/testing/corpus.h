// Where the shared test corpus is: $SHADELAB_CORPUS, else the path CMake was configured with.
#pragma once

#include <filesystem>
#include <optional>

namespace shadelab::testing {

// The corpus folder, or nullopt when it does not exist (tests then GTEST_SKIP with a message).
std::optional<std::filesystem::path> corpusDir();

}  // namespace shadelab::testing
