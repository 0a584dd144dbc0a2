// Output files appear complete or not at all: written to a temporary file beside the target, then
// renamed over it. An existing file is replaced only by a complete new one.
#pragma once

#include <filesystem>
#include <functional>

namespace shadelab {

// Checks that `path` can be written (its folder exists and is writable, it is not a folder) and
// throws Error naming the problem otherwise. Called before rendering so no work is wasted.
void checkWritable(const std::filesystem::path& path);

// Calls write(tmp) for a temporary path in the same folder, then renames tmp to `path`. On any
// exception the temporary file is removed and `path` is left as it was.
void writeAtomically(const std::filesystem::path& path, const std::function<void(const std::filesystem::path&)>& write);

}  // namespace shadelab
