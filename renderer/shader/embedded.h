// The shaders/ tree compiled into the binary (cmake/embed_files.cmake), keyed by path below shaders/.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace shadelab {

struct EmbeddedFile {
  std::string_view path;  // e.g. "common/fresnel.glsl"
  std::string_view text;
};

const std::vector<EmbeddedFile>& embeddedFiles();

// The embedded file at `path` (below shaders/), or nullopt. With SHADELAB_SHADER_DIR=DIR set, a
// file at DIR/path replaces the embedded text (development: shader edits without a rebuild).
std::optional<std::string_view> findEmbedded(std::string_view path);

}  // namespace shadelab
