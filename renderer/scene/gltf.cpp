// The glTF loader: container and JSON checks, validation (gltf_validate.cpp), tinygltf for buffers,
// images (decoded in gltf_image.cpp) and parsing behind filesystem callbacks that only read files
// the validation approved, then the conversion into shadelab::Scene.
#include "scene/gltf.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <memory>
#include <numeric>
#include <optional>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tbb/parallel_for.h>

#include "error.h"
#include "scene/gltf_internal.h"
#include "scene/gltf_tinygltf.h"
#include "scene/tangents.h"

namespace shadelab {
namespace gltf {
namespace fs = std::filesystem;

void Context::fail(const std::string& path, const std::string& what) const
{
  throw Error(path.empty() ? cat(file, ": ", what) : cat(file, ": ", path, ": ", what));
}

void Context::warn(const std::string& path, const std::string& what)
{
  if (warnings.size() < 100) warnings.push_back(path.empty() ? cat(file, ": ", what) : cat(file, ": ", path, ": ", what));
}

std::string at(const std::string& path, const std::string& member) { return path.empty() ? member : path + "." + member; }

std::string at(const std::string& path, size_t index) { return cat(path, "[", index, "]"); }

std::string hex32(uint32_t v)
{
  static const char* digits = "0123456789abcdef";
  std::string s(8, '0');
  for (int i = 7; i >= 0; --i, v >>= 4)
    s[size_t(i)] = digits[v & 15];
  return s;
}

// tinygltf's filesystem: only the files validateJson resolved, each looked up by the exact string
// tinygltf builds (base dir + "/" + its own decoding of the URI).
struct FsHooks {
  static const AllowedFile* lookup(const std::string& abs, void* user)
  {
    const FsState& state = *static_cast<const FsState*>(user);
    std::string key = abs;
    if (!state.baseDir.empty()) {
      const std::string prefix = state.baseDir.ends_with('/') ? state.baseDir : state.baseDir + "/";
      if (!abs.starts_with(prefix)) return nullptr;
      key = abs.substr(prefix.size());
    }
    auto it = state.allowed.find(key);
    return it == state.allowed.end() ? nullptr : &it->second;
  }
  static bool exists(const std::string& abs, void* user) { return lookup(abs, user) != nullptr; }
  static std::string expand(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion
  static bool read(std::vector<unsigned char>* out, std::string* err, const std::string& abs, void* user)
  {
    const AllowedFile* file = lookup(abs, user);
    if (!file) {
      if (err) *err = "refused: not a file inside the scene's directory";
      return false;
    }
    std::error_code ec;
    uint64_t size = fs::file_size(file->path, ec);
    if (ec || size > static_cast<const FsState*>(user)->maxFileBytes) {
      if (err) *err = ec ? ec.message() : "file too large";
      return false;
    }
    if (file->truncate) size = std::min(size, *file->truncate);
    std::ifstream in(file->path, std::ios::binary);
    out->resize(size_t(size));
    if (!in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size))) {
      if (err) *err = "read failed";
      return false;
    }
    return true;
  }
  static bool write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*)
  {
    if (err) *err = "shadelab never writes through tinygltf";
    return false;
  }
};

namespace {

// The file's bytes: mapped, so that the page cache's pages are read in place, with no copy and no
// first-touched memory; read into memory where it cannot be mapped.
class FileBytes {
public:
  FileBytes() = default;
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes()
  {
    if (mapped_) munmap(const_cast<uint8_t*>(data_), size_);
  }
  std::span<const uint8_t> bytes() const { return {data_, size_}; }
  bool mapped() const { return mapped_; }

  static std::unique_ptr<FileBytes> map(const fs::path& file, size_t size)
  {
    auto f = std::make_unique<FileBytes>();
    f->size_ = size;
    if (size == 0) return f;
    const int fd = open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return nullptr;
    void* p = mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    close(fd);
    if (p == MAP_FAILED) return nullptr;
    f->data_ = static_cast<const uint8_t*>(p);
    f->mapped_ = true;
    return f;
  }
  static std::unique_ptr<FileBytes> read(const fs::path& file, size_t size)
  {
    auto f = std::make_unique<FileBytes>();
    f->copy_.reset(new uint8_t[std::max<size_t>(size, 1)]);  // not zero-filled: the read is its only touch
    std::ifstream in(file, std::ios::binary);
    if (!in || !in.read(reinterpret_cast<char*>(f->copy_.get()), std::streamsize(size))) return nullptr;
    f->data_ = f->copy_.get();
    f->size_ = size;
    return f;
  }

private:
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  bool mapped_ = false;
  std::unique_ptr<uint8_t[]> copy_;
};

std::unique_ptr<FileBytes> readFile(const Context& ctx, const fs::path& file)
{
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status)) ctx.fail("", "no such file");
  if (!fs::is_regular_file(status)) ctx.fail("", "not a regular file");
  const uint64_t size = fs::file_size(file, ec);
  if (ec) ctx.fail("", cat("cannot read: ", ec.message()));
  if (size > ctx.options.limits.maxFileBytes)
    ctx.fail("", cat(size, " bytes exceed the limit of ", ctx.options.limits.maxFileBytes));
  std::unique_ptr<FileBytes> bytes = FileBytes::map(file, size_t(size));
  if (!bytes) bytes = FileBytes::read(file, size_t(size));
  if (!bytes) ctx.fail("", "cannot read the file");
  return bytes;
}

// JSON has one kind of number: 1.0 where the schema asks for an integer is the integer 1 (glTF-
// Validator accepts it; nlohmann and tinygltf keep it a float). Every float with an integral value
// that an int64 holds becomes an integer; where the schema asks for a number it stays the same
// number. Returns whether anything changed. The parse bounds the depth (64), so recursion is fine.
bool integralFloatsToIntegers(Json& v)
{
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (d != std::floor(d) || std::abs(d) > 9007199254740992.0) return false;
    if (d >= 0.0)
      v = uint64_t(d);
    else
      v = int64_t(d);
    return true;
  }
  bool changed = false;
  if (v.is_object() || v.is_array())
    for (Json& child : v)
      changed = integralFloatsToIntegers(child) || changed;
  return changed;
}

// ---- conversion ----

class Converter {
public:
  Converter(Context& ctx, const tinygltf::Model& model, const Json& doc, const Prepass& pre)
      : ctx_(ctx), model_(model), doc_(doc), pre_(pre)
  {
  }

  Scene run()
  {
    Scene scene;
    scene.name = fs::path(ctx_.file).filename().string();
    convertTextures(scene);
    convertMaterials(scene);
    convertMeshes(scene);
    convertNodes(scene);
    return scene;
  }

private:
  void convertTextures(Scene& scene)
  {
    for (size_t t = 0; t < model_.textures.size(); ++t) {
      const tinygltf::Texture& src = model_.textures[t];
      if (src.source < 0 || model_.images[size_t(src.source)].image.empty()) {
        if (src.source < 0) ctx_.warn(at("textures", t), "no image source shadelab can read; ignored");
        textureMap_.push_back(-1);
        continue;
      }
      const tinygltf::Image& img = model_.images[size_t(src.source)];
      Texture tex;
      tex.name = !src.name.empty() ? src.name : !img.name.empty() ? img.name : at("textures", t);
      tex.width = uint32_t(img.width);
      tex.height = uint32_t(img.height);
      tex.rgba8 = img.image;
      if (src.sampler >= 0) {
        const tinygltf::Sampler& s = model_.samplers[size_t(src.sampler)];
        if (s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST) tex.magFilter = Texture::Filter::Nearest;
        switch (s.minFilter) {
          case TINYGLTF_TEXTURE_FILTER_NEAREST:
            tex.minFilter = Texture::Filter::Nearest;
            tex.mipmaps = false;
            break;
          case TINYGLTF_TEXTURE_FILTER_LINEAR: tex.mipmaps = false; break;
          case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
          case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR: tex.minFilter = Texture::Filter::Nearest; break;
          default: break;  // LINEAR_MIPMAP_*, or undefined: trilinear
        }
        auto wrap = [](int w) {
          return w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? Texture::Wrap::ClampToEdge
                 : w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? Texture::Wrap::MirroredRepeat
                                                              : Texture::Wrap::Repeat;
        };
        tex.wrapS = wrap(s.wrapS);
        tex.wrapT = wrap(s.wrapT);
      }
      textureMap_.push_back(int32_t(scene.textures.size()));
      scene.textures.push_back(std::move(tex));
    }
  }

  TextureRef textureRef(int index, int texCoord, double scale, const std::string& path)
  {
    TextureRef ref;
    if (index < 0) return ref;
    ref.texture = textureMap_[size_t(index)];
    ref.texCoord = uint32_t(texCoord);
    ref.scale = float(scale);
    if (texCoord > 0) ctx_.warn(at(path, "texCoord"), cat(texCoord, ": only TEXCOORD_0 is loaded; it is used instead"));
    return ref;
  }

  void convertMaterials(Scene& scene)
  {
    const Json* list = doc_.contains("materials") ? &doc_["materials"] : nullptr;
    for (size_t i = 0; i < model_.materials.size(); ++i) {
      const tinygltf::Material& src = model_.materials[i];
      const std::string path = at("materials", i);
      Material m;
      m.name = src.name.empty() ? path : src.name;
      const auto& pbr = src.pbrMetallicRoughness;
      for (int c = 0; c < 4 && size_t(c) < pbr.baseColorFactor.size(); ++c)
        m.baseColor[c] = std::clamp(float(pbr.baseColorFactor[size_t(c)]), 0.0f, 1.0f);
      m.metallic = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
      m.roughness = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
      float strength = 1.0f;
      if (list) {
        const Json& ext = (*list)[i].value("extensions", Json::object());
        if (ext.contains("KHR_materials_emissive_strength"))
          strength = ext["KHR_materials_emissive_strength"].value("emissiveStrength", 1.0f);
        if (ext.contains("KHR_materials_transmission"))
          m.transmission = ext["KHR_materials_transmission"].value("transmissionFactor", 0.0f);
        if (ext.contains("KHR_materials_ior")) m.ior = ext["KHR_materials_ior"].value("ior", 1.5f);
      }
      for (int c = 0; c < 3 && size_t(c) < src.emissiveFactor.size(); ++c)
        m.emissive[c] = std::max(float(src.emissiveFactor[size_t(c)]), 0.0f) * strength;
      m.ambient = glm::vec3(0.0f);  // glTF has no ambient term
      const std::string pp = at(path, "pbrMetallicRoughness");
      m.baseColorTexture = textureRef(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, 1.0, at(pp, "baseColorTexture"));
      m.metallicRoughnessTexture = textureRef(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, 1.0,
                                              at(pp, "metallicRoughnessTexture"));
      m.normalTexture =
        textureRef(src.normalTexture.index, src.normalTexture.texCoord, src.normalTexture.scale, at(path, "normalTexture"));
      m.emissiveTexture = textureRef(src.emissiveTexture.index, src.emissiveTexture.texCoord, 1.0, at(path, "emissiveTexture"));
      m.doubleSided = src.doubleSided;
      if (src.alphaMode == "MASK") {
        m.alphaMode = Material::AlphaMode::Mask;
      } else if (src.alphaMode == "BLEND") {
        m.alphaMode = Material::AlphaMode::Blend;
        ctx_.warn(at(path, "alphaMode"), "BLEND is rendered opaque");
      }
      m.alphaCutoff = float(src.alphaCutoff);
      scene.materials.push_back(std::move(m));
    }
  }

  uint32_t defaultMaterial(Scene& scene)
  {
    if (!defaultMaterial_) {
      // The spec's default material (3.9.6): white, metallic 1, roughness 1.
      Material m;
      m.name = "glTF default";
      m.baseColor = glm::vec4(1.0f);
      m.metallic = 1.0f;
      m.roughness = 1.0f;
      defaultMaterial_ = uint32_t(scene.materials.size());
      scene.materials.push_back(m);
    }
    return *defaultMaterial_;
  }

  // What a primitive becomes, from its accessors' counts alone (no data read): its triangles (0: it
  // is skipped) and the vertices it is converted to.
  struct Plan {
    size_t triangles = 0;
    uint64_t vertices = 0;
    uint64_t vertexBytes = 0;  // the streams of one vertex
  };
  Plan plan(size_t m, size_t p) const
  {
    const tinygltf::Primitive& prim = model_.meshes[m].primitives[p];
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    const auto position = prim.attributes.find("POSITION");
    if (mode < TINYGLTF_MODE_TRIANGLES || position == prim.attributes.end()) return {};
    const size_t vertexCount = model_.accessors[size_t(position->second)].count;
    const size_t c = prim.indices >= 0 ? model_.accessors[size_t(prim.indices)].count : vertexCount;
    Plan out;
    out.triangles = mode == TINYGLTF_MODE_TRIANGLES ? c / 3 : c >= 3 ? c - 2 : 0;
    out.vertices = prim.attributes.contains("NORMAL") ? vertexCount : uint64_t(out.triangles) * 3;
    // Positions and normals; uvs, colours and tangents where the file has them, and tangents that
    // are generated (from uvs).
    const bool uvs = prim.attributes.contains("TEXCOORD_0");
    out.vertexBytes = 2 * sizeof(glm::vec3) + (uvs ? sizeof(glm::vec2) : 0) +
                      (prim.attributes.contains("COLOR_0") ? sizeof(glm::vec4) : 0) +
                      (prim.attributes.contains("TANGENT") || uvs ? sizeof(glm::vec4) : 0);
    return out;
  }

  // Every primitive into a mesh. The sizes are checked against the limit in file order before any
  // is converted, so no conversion allocates past it; then the primitives are converted in parallel
  // (oneTBB), each with its own warnings, which are kept in file order, as is the first error.
  void convertMeshes(Scene& scene)
  {
    struct Task {
      size_t mesh, primitive;
      Context ctx;
      std::optional<Mesh> result;
      std::exception_ptr error;
    };
    std::vector<Task> tasks;
    uint64_t sceneBytes = 0;
    for (size_t m = 0; m < model_.meshes.size(); ++m)
      for (size_t p = 0; p < model_.meshes[m].primitives.size(); ++p) {
        if (pre_.skippedPrimitives.contains({m, p})) continue;
        const Plan planned = plan(m, p);
        sceneBytes += planned.vertices * planned.vertexBytes + uint64_t(planned.triangles) * 3 * sizeof(uint32_t);
        if (sceneBytes > ctx_.options.limits.maxSceneBytes)
          ctx_.fail(at(at(at("meshes", m), "primitives"), p),
                    cat("the meshes need ", sceneBytes >> 20, " MiB of vertices and indices, over the limit of ",
                        ctx_.options.limits.maxSceneBytes >> 20, " MiB"));
        if (planned.triangles > 0 && model_.meshes[m].primitives[p].material < 0) defaultMaterial(scene);
        Task t{m, p, ctx_, std::nullopt, nullptr};
        t.ctx.warnings.clear();
        tasks.push_back(std::move(t));
      }
    tbb::parallel_for(size_t(0), tasks.size(), [&](size_t k) {
      Task& t = tasks[k];
      try {
        t.result = convertPrimitive(t.ctx, t.mesh, t.primitive);
      } catch (...) {
        t.error = std::current_exception();
      }
    });
    meshPrimitives_.assign(model_.meshes.size(), {});
    for (Task& t : tasks) {
      ctx_.warnings.insert(ctx_.warnings.end(), t.ctx.warnings.begin(), t.ctx.warnings.end());
      if (t.error) std::rethrow_exception(t.error);
      if (!t.result) continue;
      meshPrimitives_[t.mesh].push_back(uint32_t(scene.meshes.size()));
      scene.meshes.push_back(std::move(*t.result));
    }
  }

  // Reads an attribute straight into out, one T per vertex (a VEC3 colour gets alpha 1), every
  // value finite, then `finish` on each in the same pass; out stays empty where the primitive has
  // no such attribute.
  template <class T, class Finish = void (*)(T&)>
  void attribute(
    const Context& ctx, const tinygltf::Primitive& prim, const char* semantic, const std::string& path, Stream<T>& out,
    Finish finish = [](T&) {}) const
  {
    auto it = prim.attributes.find(semantic);
    if (it == prim.attributes.end()) return;
    const std::string ap = at(at(path, "attributes"), semantic);
    const tinygltf::Accessor& a = model_.accessors[size_t(it->second)];
    constexpr uint32_t stride = sizeof(T) / sizeof(float);
    const uint32_t comps = componentCount(a.type);
    out.resize(a.count);
    float* f = reinterpret_cast<float*>(out.data());
    readAccessorFloats(ctx, model_, it->second, ap, f, stride);
    for (size_t i = 0; i < a.count; ++i) {
      for (uint32_t c = 0; c < comps; ++c)
        if (!std::isfinite(f[i * stride + c]))
          ctx.fail(ap,
                   cat("element ", i, " of accessors[", it->second, "] is ", std::isnan(f[i * stride + c]) ? "NaN" : "infinite"));
      for (uint32_t c = comps; c < stride; ++c)
        f[i * stride + c] = 1.0f;
      finish(out[i]);
    }
  }

  // One primitive (a task of convertMeshes: reads only the model, writes only its own Context).
  // Every stream is written once, where it stays: the device draws from the same pages.
  std::optional<Mesh> convertPrimitive(Context& ctx, size_t m, size_t p) const
  {
    const tinygltf::Primitive& prim = model_.meshes[m].primitives[p];
    const std::string path = at(at(at("meshes", m), "primitives"), p);
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode < TINYGLTF_MODE_TRIANGLES) {
      static const char* names[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
      ctx.warn(at(path, "mode"), cat(names[mode], " primitives are not rendered; skipped"));
      return std::nullopt;
    }
    if (!prim.attributes.contains("POSITION")) {
      ctx.warn(path, "no POSITION attribute; skipped");
      return std::nullopt;
    }
    const size_t vertexCount = model_.accessors[size_t(prim.attributes.at("POSITION"))].count;
    const size_t c = prim.indices >= 0 ? model_.accessors[size_t(prim.indices)].count : vertexCount;
    size_t triangles = 0;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      triangles = c / 3;
      if (c % 3) ctx.warn(path, cat(c, " vertices are not a multiple of 3 for TRIANGLES; the last ", c % 3, " are ignored"));
    } else {
      triangles = c >= 3 ? c - 2 : 0;
    }

    Mesh mesh;
    attribute(ctx, prim, "POSITION", path, mesh.positions);
    // Triangle corners as vertex indices, strips and fans unrolled (spec 3.7.2.1); a list's
    // corners are read straight into the index stream.
    Stream<uint32_t> corners;
    Stream<uint32_t>& tri = mode == TINYGLTF_MODE_TRIANGLES ? mesh.indices : corners;
    tri.resize(c);
    if (prim.indices >= 0) {
      readAccessorIndices(ctx, model_, prim.indices, at(path, "indices"), tri.data());
      for (size_t k = 0; k < c; ++k)
        if (tri[k] >= vertexCount)
          ctx.fail(at(path, "indices"), cat("element ", k, " of accessors[", prim.indices, "] is ", tri[k],
                                            ", not below the vertex count ", vertexCount));
    } else {
      std::iota(tri.begin(), tri.end(), 0u);
    }
    if (triangles == 0) {
      ctx.warn(path, "no triangles; skipped");
      return std::nullopt;
    }
    mesh.indices.resize(triangles * 3);
    if (mode != TINYGLTF_MODE_TRIANGLES) {
      for (size_t t = 0; t < triangles; ++t) {
        size_t a = t, b = t + 1 + t % 2, d = t + 2 - t % 2;  // strip
        if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
          a = t + 1;
          b = t + 2;
          d = 0;
        }
        mesh.indices[3 * t] = corners[a];
        mesh.indices[3 * t + 1] = corners[b];
        mesh.indices[3 * t + 2] = corners[d];
      }
      corners = {};
    }

    mesh.name = model_.meshes[m].name.empty() ? path : cat(model_.meshes[m].name, "/", p);
    mesh.material = prim.material >= 0 ? uint32_t(prim.material) : *defaultMaterial_;
    attribute(ctx, prim, "NORMAL", path, mesh.normals, [](glm::vec3& n) {
      const float len = glm::length(n);
      n = len > 0.0f ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
    });
    attribute(ctx, prim, "TEXCOORD_0", path, mesh.uvs);
    attribute(ctx, prim, "COLOR_0", path, mesh.colors);
    attribute(ctx, prim, "TANGENT", path, mesh.tangents, [](glm::vec4& t) {
      const float len = glm::length(glm::vec3(t));
      t = glm::vec4(len > 0.0f ? glm::vec3(t) / len : glm::vec3(1.0f, 0.0f, 0.0f), t.w < 0.0f ? -1.0f : 1.0f);
    });
    if (mesh.normals.empty()) flatten(mesh);
    if (!mesh.tangents.empty()) {
      mesh.hasTangents = true;
    } else if (ctx.options.generateTangents && !mesh.uvs.empty()) {
      generateTangents(mesh);
    }
    return mesh;
  }

  // No normals: flat shading, so every triangle gets its own three vertices with the face's
  // normal (spec 3.7.2.1).
  static void flatten(Mesh& mesh)
  {
    const Stream<uint32_t> tri = std::move(mesh.indices);
    auto expand = [&tri](auto& stream) {
      if (stream.empty()) return;
      std::remove_reference_t<decltype(stream)> out(tri.size());
      for (size_t k = 0; k < tri.size(); ++k)
        out[k] = stream[tri[k]];
      stream = std::move(out);
    };
    expand(mesh.positions);
    expand(mesh.uvs);
    expand(mesh.colors);
    expand(mesh.tangents);
    mesh.normals.resize(tri.size());
    for (size_t k = 0; k < tri.size(); k += 3) {
      const glm::vec3* v = &mesh.positions[k];
      const glm::vec3 n = glm::cross(v[1] - v[0], v[2] - v[0]);
      const float len = glm::length(n);
      const glm::vec3 normal = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
      mesh.normals[k] = mesh.normals[k + 1] = mesh.normals[k + 2] = normal;
    }
    mesh.indices.resize(tri.size());
    std::iota(mesh.indices.begin(), mesh.indices.end(), 0u);
  }

  static glm::mat4 localTransform(const tinygltf::Node& node)
  {
    if (node.matrix.size() == 16) {
      glm::mat4 m;
      for (int i = 0; i < 16; ++i)
        glm::value_ptr(m)[i] = float(node.matrix[size_t(i)]);  // column-major, as glTF
      return m;
    }
    glm::mat4 m(1.0f);
    if (node.translation.size() == 3)
      m = glm::translate(m, glm::vec3(float(node.translation[0]), float(node.translation[1]), float(node.translation[2])));
    if (node.rotation.size() == 4) {
      glm::quat q(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]), float(node.rotation[2]));
      const float len = glm::length(q);
      m = m * glm::mat4_cast(len > 0.0f ? q / len : glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    }
    if (node.scale.size() == 3) m = glm::scale(m, glm::vec3(float(node.scale[0]), float(node.scale[1]), float(node.scale[2])));
    return m;
  }

  void convertNodes(Scene& scene)
  {
    const size_t nodeCount = model_.nodes.size();
    std::vector<bool> isChild(nodeCount, false);
    for (const tinygltf::Node& n : model_.nodes)
      for (int c : n.children)
        isChild[size_t(c)] = true;

    std::vector<int> roots;
    int sceneIndex = -1;
    if (ctx_.options.scene) {
      if (*ctx_.options.scene < 0 || size_t(*ctx_.options.scene) >= model_.scenes.size())
        throw UsageError(cat(ctx_.file, ": --scene ", *ctx_.options.scene, ": the file has ", model_.scenes.size(), " scene",
                             model_.scenes.size() == 1 ? "" : "s"));
      sceneIndex = *ctx_.options.scene;
    } else if (model_.defaultScene >= 0) {
      sceneIndex = model_.defaultScene;
    } else if (!model_.scenes.empty()) {
      sceneIndex = 0;
    }
    if (sceneIndex >= 0) {
      roots = model_.scenes[size_t(sceneIndex)].nodes;
      if (!model_.scenes[size_t(sceneIndex)].name.empty()) scene.name += " (" + model_.scenes[size_t(sceneIndex)].name + ")";
    } else {
      for (size_t n = 0; n < nodeCount; ++n)
        if (!isChild[n]) roots.push_back(int(n));
      if (!roots.empty()) ctx_.warn("scenes", "the file defines no scene; every root node is shown");
    }

    // World transforms of the nodes in the scene (validateJson guaranteed a forest).
    std::vector<std::optional<glm::mat4>> world(nodeCount);
    std::vector<std::pair<int, glm::mat4>> stack;
    for (int r : roots)
      stack.emplace_back(r, glm::mat4(1.0f));
    while (!stack.empty()) {
      const auto [n, parent] = stack.back();
      stack.pop_back();
      if (world[size_t(n)]) continue;  // a root listed twice
      const glm::mat4 w = parent * localTransform(model_.nodes[size_t(n)]);
      for (int i = 0; i < 16; ++i)
        if (!std::isfinite(glm::value_ptr(w)[i])) ctx_.fail(at("nodes", size_t(n)), "the world transform is not finite");
      world[size_t(n)] = w;
      for (int c : model_.nodes[size_t(n)].children)
        stack.emplace_back(c, w);
    }

    const Json* docNodes = doc_.contains("nodes") ? &doc_["nodes"] : nullptr;
    const Json* docLights = nullptr;
    if (doc_.contains("extensions") && doc_["extensions"].contains("KHR_lights_punctual") &&
        doc_["extensions"]["KHR_lights_punctual"].contains("lights"))
      docLights = &doc_["extensions"]["KHR_lights_punctual"]["lights"];

    // Everything in node index order, so --camera N and the tests see a stable order.
    for (size_t n = 0; n < nodeCount; ++n) {
      if (!world[n]) continue;
      const tinygltf::Node& node = model_.nodes[n];
      const glm::mat4& w = *world[n];
      const std::string name = node.name.empty() ? at("nodes", n) : node.name;
      if (node.mesh >= 0)
        for (uint32_t mesh : meshPrimitives_[size_t(node.mesh)])
          scene.instances.push_back(Instance{mesh, w, name});
      if (node.camera >= 0) scene.cameras.push_back(camera(model_.cameras[size_t(node.camera)], w, name));
      if (docNodes && docLights) {
        const Json& ext = (*docNodes)[n].value("extensions", Json::object());
        if (ext.contains("KHR_lights_punctual"))
          scene.lights.push_back(light((*docLights)[ext["KHR_lights_punctual"]["light"].get<size_t>()], w, name));
      }
    }
  }

  static Camera camera(const tinygltf::Camera& src, const glm::mat4& world, const std::string& nodeName)
  {
    Camera c;
    c.name = src.name.empty() ? nodeName : src.name;
    // Cameras ignore scale: keep the rotation and position of the node.
    c.cameraToWorld = world;
    for (int i = 0; i < 3; ++i) {
      const float len = glm::length(glm::vec3(world[i]));
      if (len > 0.0f) c.cameraToWorld[i] = world[i] / len;
    }
    if (src.type == "orthographic") {
      c.type = Camera::Type::Orthographic;
      c.xmag = float(src.orthographic.xmag);
      c.ymag = float(src.orthographic.ymag);
      c.znear = float(src.orthographic.znear);
      c.zfar = float(src.orthographic.zfar);
    } else {
      c.type = Camera::Type::Perspective;
      c.yfov = float(src.perspective.yfov);
      if (src.perspective.aspectRatio > 0.0) c.aspect = float(src.perspective.aspectRatio);
      c.znear = float(src.perspective.znear);
      if (src.perspective.zfar > 0.0) c.zfar = float(src.perspective.zfar);
    }
    return c;
  }

  static Light light(const Json& src, const glm::mat4& world, const std::string& nodeName)
  {
    Light l;
    l.name = src.value("name", nodeName);
    const std::string type = src.value("type", "point");
    l.type = type == "directional" ? Light::Type::Directional : type == "spot" ? Light::Type::Spot : Light::Type::Point;
    if (src.contains("color"))
      l.color = glm::vec3(src["color"][0].get<float>(), src["color"][1].get<float>(), src["color"][2].get<float>());
    l.intensity = src.value("intensity", 1.0f);
    if (src.contains("range") && l.type != Light::Type::Directional) l.range = src["range"].get<float>();
    l.position = glm::vec3(world[3]);
    const glm::vec3 dir = -glm::vec3(world[2]);  // lights shine down their node's -z
    l.direction = glm::length(dir) > 0.0f ? glm::normalize(dir) : glm::vec3(0.0f, 0.0f, -1.0f);
    if (l.type == Light::Type::Spot) {
      const Json& spot = src["spot"];
      l.innerConeAngle = spot.value("innerConeAngle", 0.0f);
      l.outerConeAngle = spot.value("outerConeAngle", 0.7853981633974483f);
    }
    return l;
  }

  Context& ctx_;
  const tinygltf::Model& model_;
  const Json& doc_;
  const Prepass& pre_;
  std::vector<int32_t> textureMap_;                    // glTF texture -> Scene::textures or -1
  std::vector<std::vector<uint32_t>> meshPrimitives_;  // glTF mesh -> Scene::meshes
  std::optional<uint32_t> defaultMaterial_;
};

struct DepthExceeded {};

Scene load(std::span<const uint8_t> bytes, Context& ctx)
{
  const std::string ext = [&] {
    std::string e = fs::path(ctx.file).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
  }();
  std::optional<GlbChunks> glb;
  std::span<const uint8_t> jsonBytes = bytes;
  if (looksLikeGlb(bytes) || ext == ".glb") {
    glb = parseGlb(ctx, bytes);
    jsonBytes = glb->json;
  }
  if (jsonBytes.size() >= 3 && jsonBytes[0] == 0xEF && jsonBytes[1] == 0xBB && jsonBytes[2] == 0xBF)
    ctx.fail("JSON", "starts with a UTF-8 byte order mark, which glTF forbids");

  // nlohmann's parser is iterative, but tinygltf converts extras recursively: cap the nesting.
  Json doc;
  try {
    doc = Json::parse(jsonBytes.begin(), jsonBytes.end(), [](int depth, Json::parse_event_t, Json&) {
      if (depth > 64) throw DepthExceeded{};
      return true;
    });
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for a number beyond double's range
    std::string what = e.what();
    if (const size_t close = what.find("] "); what.starts_with("[json.exception") && close != std::string::npos)
      what = what.substr(close + 2);
    ctx.fail("JSON", what);
  } catch (const DepthExceeded&) {
    ctx.fail("JSON", "nested more than 64 levels deep");
  }
  if (!doc.is_object()) ctx.fail("JSON", "the top level is not an object");

  const bool integralFloats = integralFloatsToIntegers(doc);
  Prepass pre = validateJson(ctx, doc, glb);
  pre.patched = pre.patched || integralFloats;

  FsState fsState;
  fsState.baseDir = ctx.baseDir.empty() ? std::string() : fs::canonical(ctx.baseDir).string();
  fsState.allowed = pre.allowedFiles;
  fsState.maxFileBytes = ctx.options.limits.maxFileBytes;
  ImageState imageState{&ctx, {}};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&FsHooks::exists, &FsHooks::expand, &FsHooks::read, &FsHooks::write, &fsState});
  loader.SetImageLoader(&loadImage, &imageState);

  // Buffers stay where they are: the GLB's BIN chunk in the file's bytes, and the files that
  // buffers name, mapped. tinygltf gets the JSON with those buffers as one-byte placeholders, so it
  // does not copy the geometry (for a 97 MB scene, 97 MB less memory and 0.3 s). Where an image
  // lies in a buffer, tinygltf, which decodes images, keeps its copy of that one.
  const size_t bufferCount = pre.bufferBytes.size();
  std::vector<bool> imageIn(bufferCount, false);
  if (const Json* images = doc.contains("images") ? &doc["images"] : nullptr)
    for (const Json& image : *images)
      if (image.contains("bufferView"))
        if (const size_t b = doc["bufferViews"][image["bufferView"].get<size_t>()].value("buffer", size_t(0)); b < bufferCount)
          imageIn[b] = true;
  std::vector<std::optional<std::span<const uint8_t>>> inPlace(bufferCount);
  std::vector<std::unique_ptr<FileBytes>> mapped;
  bool binPlaced = false;  // the GLB's BIN chunk: tinygltf then gets the JSON alone
  for (size_t b = 0; b < bufferCount; ++b) {
    if (imageIn[b] || pre.placeholderBuffer[b]) continue;
    const Json& buffer = doc["buffers"][b];
    if (!buffer.contains("uri")) {
      if (b == 0 && glb && glb->bin) {
        inPlace[b] = glb->bin->first(size_t(pre.bufferBytes[0]));  // checkBuffers: it fits
        binPlaced = true;
      }
    } else if (const std::string uri = buffer["uri"].get<std::string>(); !isDataUri(uri)) {
      const auto file = pre.allowedFiles.find(tinygltfDecodedUri(uri));
      if (file == pre.allowedFiles.end()) continue;
      if (auto bytes = FileBytes::map(file->second.path, size_t(pre.bufferBytes[b]))) {  // checkBuffers: it holds them
        inPlace[b] = bytes->bytes();
        mapped.push_back(std::move(bytes));
      }
    }
  }
  // The JSON tinygltf reads, where it is not the file's own: the placed buffers as placeholders,
  // or what the preflight patched.
  std::optional<std::string> rewritten;
  if (std::any_of(inPlace.begin(), inPlace.end(), [](const auto& p) { return p.has_value(); })) {
    Json placed = doc;
    for (size_t b = 0; b < bufferCount; ++b)
      if (inPlace[b]) {
        placed["buffers"][b]["uri"] = "data:application/octet-stream;base64,AA==";
        placed["buffers"][b]["byteLength"] = 1;
      }
    rewritten = placed.dump();
  } else if (pre.patched) {
    rewritten = doc.dump();
  }

  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  if (glb && !binPlaced) {
    if (rewritten || !glb->canonical) {
      const std::vector<uint8_t> rebuilt =
        buildGlb(rewritten ? *rewritten : std::string(jsonBytes.begin(), jsonBytes.end()), glb->bin);
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn, rebuilt.data(), unsigned(rebuilt.size()), fsState.baseDir);
    } else {
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), glb->length, fsState.baseDir);
    }
  } else if (rewritten) {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, rewritten->data(), unsigned(rewritten->size()), fsState.baseDir);
  } else {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(jsonBytes.data()),
                                    unsigned(jsonBytes.size()), fsState.baseDir);
  }
  if (!imageState.error.empty()) throw Error(imageState.error);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' '))
      err.pop_back();
    ctx.fail("tinygltf", err.empty() ? "failed to load" : err);
  }
  for (size_t b = 0; b < model.buffers.size() && b < pre.bufferBytes.size(); ++b) {
    if (inPlace[b]) {
      ctx.bufferData.push_back(*inPlace[b]);
      continue;
    }
    if (!pre.placeholderBuffer[b] && model.buffers[b].data.size() < pre.bufferBytes[b])
      ctx.fail(at("buffers", b), cat("holds ", model.buffers[b].data.size(), " bytes, not the declared ", pre.bufferBytes[b]));
    ctx.bufferData.emplace_back(model.buffers[b].data);
  }
  if (model.buffers.size() != pre.bufferBytes.size() || model.accessors.size() != pre.unknownAccessorType.size())
    ctx.fail("tinygltf", "the parsed model does not match the validated JSON");

  Scene scene = Converter(ctx, model, doc, pre).run();
  scene.warnings = std::move(ctx.warnings);
  for (const auto& m : mapped)
    scene.mappedBytes += m->bytes().size();
  return scene;
}

}  // namespace
}  // namespace gltf

Scene loadGltf(const std::filesystem::path& file, const GltfOptions& options)
{
  gltf::Context ctx;
  ctx.file = file.string();
  ctx.options = options;
  const std::filesystem::path parent = file.parent_path();
  ctx.baseDir = parent.empty() ? std::filesystem::path(".") : parent;
  const std::unique_ptr<gltf::FileBytes> bytes = gltf::readFile(ctx, file);
  Scene scene = gltf::load(bytes->bytes(), ctx);
  scene.mappedBytes += bytes->mapped() ? bytes->bytes().size() : 0;
  return scene;
}

Scene loadGltfFromMemory(std::span<const uint8_t> bytes, const std::filesystem::path& name, const std::filesystem::path& baseDir,
                         const GltfOptions& options)
{
  gltf::Context ctx;
  ctx.file = name.string();
  ctx.options = options;
  ctx.baseDir = baseDir;
  if (bytes.size() > options.limits.maxFileBytes)
    ctx.fail("", gltf::cat(bytes.size(), " bytes exceed the limit of ", options.limits.maxFileBytes));
  return gltf::load(bytes, ctx);
}

}  // namespace shadelab
