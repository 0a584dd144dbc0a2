// libFuzzer entry point for the glTF loader: any input either loads or throws shadelab::Error;
// anything else (a crash, a sanitizer report, another exception, a hang) is a bug.
#include <cstddef>
#include <cstdint>

#include "error.h"
#include "scene/gltf.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  shadelab::GltfOptions options;
  // Smaller caps than the defaults so the fuzzer's memory limit measures leaks, not big scenes.
  options.limits.maxAccessorElements = 1u << 20;
  options.limits.maxZeroAccessorElements = 1u << 16;
  options.limits.maxSceneBytes = 256u << 20;
  options.limits.maxImagePixels = 1u << 22;
  try {
    // No base directory: external URIs are refused, so the fuzzer never touches the filesystem.
    shadelab::loadGltfFromMemory({data, size}, "fuzz.gltf", {}, options);
  } catch (const shadelab::Error&) {
  }
  return 0;
}
