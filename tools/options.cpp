#include "options.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <functional>

#include "error.h"
#include "scene/meshes.h"
#include "vk/context.h"

namespace shadelab {

namespace {

std::string figure(double v)
{
  char s[32];
  std::snprintf(s, sizeof s, "%g", v);
  return s;
}

}  // namespace

CLI::Validator finiteNumber(double min, double max, bool minExclusive)
{
  const std::string range = std::string(minExclusive ? "(" : "[") + figure(min) + ", " + figure(max) + "]";
  return CLI::Validator(
    [=](std::string& text) -> std::string {
      const char* begin = text.c_str();
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (text.empty() || end == begin || *end != '\0') return "'" + text + "' is not a number (expected one in " + range + ")";
      if (!std::isfinite(v)) return "'" + text + "' is not a finite number (expected one in " + range + ")";
      if (v < min || (minExclusive && v == min) || v > max) return text + " is outside " + range;
      return "";
    },
    "NUMBER in " + range, "finite number");
}

CLI::Validator nonEmpty()
{
  return CLI::Validator([](std::string& text) { return text.empty() ? std::string("an empty value") : std::string(); }, "",
                        "non-empty");
}

void checkInputFile(const std::string& role, const std::string& path)
{
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode))
    return;  // a missing file is reported by whoever reads it, with its own message
  const char* kind = S_ISDIR(st.st_mode)                          ? "a directory"
                     : S_ISFIFO(st.st_mode)                       ? "a FIFO"
                     : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                     : S_ISSOCK(st.st_mode)                       ? "a socket"
                                                                  : "a special file";
  throw Error(role + " " + path + ": is " + kind + ", not a regular file");
}

namespace {

// The largest ring count in [2, 4096] for which fits(sphere) holds, or 1 when none does.
int64_t largestFitting(const std::function<bool(const MeshSize&)>& fits)
{
  int64_t lo = 1, hi = 4096;
  while (lo < hi) {
    const int64_t mid = (lo + hi + 1) / 2;
    if (fits(sphereSize(uint32_t(mid))))
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

uint64_t availableHostBytes()
{
  std::ifstream in("/proc/meminfo");
  std::string key;
  uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024;
  return uint64_t(::sysconf(_SC_PHYS_PAGES)) * uint64_t(::sysconf(_SC_PAGE_SIZE));
}

std::string megabytes(uint64_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MB"; }

}  // namespace

void checkTessellationFitsHost(int64_t rings)
{
  // The mesh, its copy for upload and the device's copy (host memory too on a CPU device).
  const uint64_t available = availableHostBytes();
  auto fits = [&](const MeshSize& m) { return 3 * (m.vertexBytes() + m.indexBytes()) <= available; };
  const MeshSize need = sphereSize(uint32_t(rings));
  if (!fits(need))
    throw UsageError("--tessellation " + std::to_string(rings) + ": the spheres' buffers (" +
                     megabytes(need.vertexBytes() + need.indexBytes()) + ", about three copies while uploading) do not fit the " +
                     megabytes(available) + " of memory available; at most " + std::to_string(largestFitting(fits)) +
                     " rings here");
}

void checkTessellationFitsDevice(int64_t rings, const Context& ctx)
{
  const auto props =
    ctx.physicalDevice().getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceMaintenance3Properties>();
  // Each stream is its own buffer; positions and indices are also storage buffers (flat shading
  // pulls its corners from them), and the tangents are the largest stream.
  const uint64_t storage = ctx.limits().maxStorageBufferRange;
  const uint64_t allocation = props.get<vk::PhysicalDeviceMaintenance3Properties>().maxMemoryAllocationSize;
  auto fits = [&](const MeshSize& m) {
    return m.vertices * sizeof(glm::vec3) <= storage && m.indexBytes() <= storage && m.vertices * sizeof(glm::vec4) <= allocation;
  };
  const MeshSize need = sphereSize(uint32_t(rings));
  if (!fits(need))
    throw UsageError("--tessellation " + std::to_string(rings) + ": the spheres' position and index streams (" +
                     megabytes(need.vertices * sizeof(glm::vec3)) + ", " + megabytes(need.indexBytes()) + ") exceed the " +
                     megabytes(storage) + " one storage buffer may have on " + ctx.deviceInfo().name +
                     " (maxStorageBufferRange, maxMemoryAllocationSize); at most " + std::to_string(largestFitting(fits)) +
                     " rings there");
}

}  // namespace shadelab
