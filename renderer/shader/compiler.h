// GLSL to SPIR-V with glslang, at run time. #include resolves against the including file's folder,
// the caller's include directories, then the shaders embedded in the binary.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace shadelab {

enum class ShaderStage { Vertex, Fragment, Compute };

struct ShaderSource {
  std::string name;  // shown in errors: an embedded path ("raster/mesh.frag") or a file path
  std::string text;
};

struct CompileOptions {
  std::vector<std::pair<std::string, std::string>> defines;  // #define NAME VALUE, before the source
  std::vector<std::filesystem::path> includeDirs;
  // Generated files #include can name, looked up before anything else (e.g. "sl_brdf_model.glsl").
  std::vector<std::pair<std::string, std::string>> virtualFiles;
};

// One compiler message, located in the original file (not the preprocessed text).
struct CompileMessage {
  std::string file;
  int line = 0;  // 0: not tied to a line
  std::string text;
  bool error = true;
  std::string toString() const;  // "file:line: error: text"
};

struct CompileResult {
  std::vector<uint32_t> spirv;  // empty on failure
  std::vector<CompileMessage> messages;
  bool ok() const { return !spirv.empty(); }
  std::string errorText() const;  // every message, one per line
};

// Compiles for Vulkan 1.3 / SPIR-V 1.6. Never throws on bad GLSL: errors come back as messages.
// Successful results are cached on disk ($SHADELAB_SHADER_CACHE, else ~/.cache/shadelab/spirv;
// SHADELAB_SHADER_CACHE=0 turns it off), keyed by the source, defines, generated files, the
// embedded shaders and glslang's version; compiles with user include folders are not cached.
CompileResult compileGlsl(const ShaderSource& source, ShaderStage stage, const CompileOptions& options = {});

// The same without the cache.
CompileResult compileWithGlslang(const ShaderSource& source, ShaderStage stage, const CompileOptions& options = {});

// Loads an embedded shader by path and compiles it; throws Error when it is not embedded.
CompileResult compileEmbedded(std::string_view path, ShaderStage stage, const CompileOptions& options = {});

// Runs the SPIRV-Tools validator for Vulkan 1.3; returns its message, or "" when the module is valid.
std::string validateSpirv(const std::vector<uint32_t>& spirv);

}  // namespace shadelab
