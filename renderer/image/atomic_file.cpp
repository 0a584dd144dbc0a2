#include "image/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <random>

#include <unistd.h>

#include "error.h"

namespace shadelab {

namespace fs = std::filesystem;

void checkWritable(const fs::path& path)
{
  std::error_code ec;
  if (path.empty())
    throw Error("no output path given");
  if (fs::is_directory(path, ec))
    throw Error(path.string() + ": is a directory, not a file");
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(dir, ec))
    throw Error(path.string() + ": the folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw Error(path.string() + ": the folder " + dir.string() + " is not writable (" + std::strerror(errno) + ")");
  if (fs::exists(path, ec) && ::access(path.c_str(), W_OK) != 0)
    throw Error(path.string() + ": the existing file is not writable (" + std::strerror(errno) + ")");
}

void writeAtomically(const fs::path& path, const std::function<void(const fs::path&)>& write)
{
  checkWritable(path);
  std::random_device rd;
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp" + std::to_string(rd() % 1000000));
  try {
    write(tmp);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec)
      throw Error(path.string() + ": cannot replace the file: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

}  // namespace shadelab
