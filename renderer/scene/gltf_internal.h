// Pieces of the glTF loader shared between its translation units; not part of the renderer's API.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include <sstream>

#include <nlohmann/json.hpp>

#include "scene/gltf.h"

namespace tinygltf {
class Model;
struct Image;
}  // namespace tinygltf

namespace shadelab::gltf {

using Json = nlohmann::json;

// Message building (libstdc++ 12 has no <format>).
template <class... Args>
std::string cat(const Args&... args)
{
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}
std::string hex32(uint32_t v);

// What every check needs: the file name for messages and the options' limits.
struct Context {
  std::string file;               // as shown in messages
  std::filesystem::path baseDir;  // empty: no external files at all
  GltfOptions options;
  std::vector<std::string> warnings;
  // Each buffer's bytes, as the accessors read them: tinygltf's copy, or the GLB BIN chunk in the
  // file's own bytes (gltf.cpp, load).
  std::vector<std::span<const uint8_t>> bufferData;
  [[noreturn]] void fail(const std::string& path, const std::string& what) const;
  void warn(const std::string& path, const std::string& what);
};

// "accessors[3].count" style paths.
std::string at(const std::string& path, const std::string& member);
std::string at(const std::string& path, size_t index);

// ---- GLB container (gltf_glb.cpp) ----
struct GlbChunks {
  std::span<const uint8_t> json;
  std::optional<std::span<const uint8_t>> bin;
  bool canonical = true;  // exactly [JSON][BIN?] covering the header's length: tinygltf can take it as is
  uint32_t length = 0;    // the header's total length (trailing bytes past it are ignored)
};
bool looksLikeGlb(std::span<const uint8_t> bytes);
GlbChunks parseGlb(const Context& ctx, std::span<const uint8_t> bytes);
// A [header][JSON][BIN] container tinygltf accepts, for patched JSON or non-canonical chunk lists.
std::vector<uint8_t> buildGlb(std::string_view json, std::optional<std::span<const uint8_t>> bin);

// ---- URIs (gltf_uri.cpp) ----
// A file a URI may read; the tinygltf callbacks refuse everything else.
struct AllowedFile {
  std::filesystem::path path;        // canonical, inside the scene's directory
  std::optional<uint64_t> truncate;  // a buffer's byteLength: longer files are cut (padding)
};
struct DataUri {
  std::string mime;
  uint64_t decodedSize = 0;
  bool tinygltfReadable = true;  // false: hand tinygltf base64DataUri(bytes) instead
  std::vector<uint8_t> bytes;    // decoded, only when !tinygltfReadable
};
// data: URIs (RFC 2397), base64 checked strictly, percent-encoded payloads decoded.
bool isDataUri(const std::string& uri);
std::string base64DataUri(const std::vector<uint8_t>& data, const char* mime);
DataUri checkDataUri(const Context& ctx, const std::string& path, const std::string& uri);
// Any other URI: relative, no scheme, percent-decoded, no escape from the directory; the file must
// exist inside it (symlinks resolved). Returns the canonical file.
std::filesystem::path resolveFileUri(const Context& ctx, const std::string& path, const std::string& uri);
// tinygltf's own (form-style) decoding of a URI, to recognise its requests in the callbacks.
std::string tinygltfDecodedUri(const std::string& uri);

struct FsState {
  std::string baseDir;                         // as handed to tinygltf
  std::map<std::string, AllowedFile> allowed;  // key: tinygltfDecodedUri(uri)
  uint64_t maxFileBytes = 0;
};
struct FsHooks;  // tinygltf::FsCallbacks built around an FsState (gltf.cpp)

// ---- JSON validation before tinygltf sees the file (gltf_validate.cpp) ----
struct Prepass {
  std::vector<uint64_t> bufferBytes;      // declared byteLength, what the data will hold
  std::vector<bool> placeholderBuffer;    // no data (no uri, not the GLB buffer); patched for tinygltf
  std::vector<bool> unknownAccessorType;  // patched to SCALAR for tinygltf; an error if used
  std::map<std::string, AllowedFile> allowedFiles;
  bool patched = false;                                   // the JSON must be re-serialised for tinygltf
  bool quantized = false;                                 // KHR_mesh_quantization used
  std::set<std::pair<size_t, size_t>> skippedPrimitives;  // (mesh, primitive) that draw nothing
};
Prepass validateJson(Context& ctx, Json& doc, const std::optional<GlbChunks>& glb);

// ---- Images (gltf_image.cpp) ----
struct ImageState {
  Context* ctx = nullptr;
  std::string error;  // a fatal problem; tinygltf's own message would lack the path
};
// tinygltf's image callback (user: an ImageState): bytes from a data URI, an approved file, or a
// bufferView whose range validateJson checked. Decodes to RGBA8 within the pixel limit; data that
// does not decode is a warning and leaves the image empty; an image over the limit sets state.error.
bool loadImage(tinygltf::Image* image, int index, std::string* err, std::string* warn, int reqWidth, int reqHeight,
               const unsigned char* bytes, int size, void* user);

// ---- Accessor reading (gltf_accessors.cpp) ----
// Every value of the accessor as float (normalized integers mapped per the spec, others cast),
// `components` per element; sparse substitution applied. Ranges were checked by validateJson.
std::vector<float> readAccessorFloats(const Context& ctx, const tinygltf::Model& model, int accessor, const std::string& path);
// The same into out, element i at out + i * stride (stride >= the accessor's components): where
// the data is to stay, with no copy between. Dense floats are copied as they are.
void readAccessorFloats(const Context& ctx, const tinygltf::Model& model, int accessor, const std::string& path, float* out,
                        uint32_t stride);
// The accessor's count of indices into out.
void readAccessorIndices(const Context& ctx, const tinygltf::Model& model, int accessor, const std::string& path, uint32_t* out);
uint32_t componentSize(int componentType);              // 0 when unknown
uint32_t componentCount(int type);                      // tinygltf type code; 0 when unknown
uint64_t elementSize(int componentType, int type);      // with the spec's matrix column padding
uint64_t lastElementSize(int componentType, int type);  // the same without the last column's padding

}  // namespace shadelab::gltf
