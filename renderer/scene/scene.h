// The renderer's scene model: what every loader (the built-in scenes, glTF) produces and what the
// render pass consumes. Plain data, no Vulkan; world space is right-handed, y up, metres.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/stream.h"

namespace shadelab {

// What a vertex is where a mesh has no stream of it (Mesh): the values the shaders and the ray
// tracer use in its place.
inline constexpr glm::vec4 kDefaultTangent{1.0f, 0.0f, 0.0f, 1.0f};
inline constexpr glm::vec2 kDefaultUv{0.0f};
inline constexpr glm::vec4 kDefaultColor{1.0f};

// An indexed triangle list; every loader converts strips and fans to lists. One stream per vertex
// attribute, each either empty (the file has none: its default above) or one value per position,
// so a mesh holds what its file holds and the device draws from these very pages (scene/stream.h).
struct Mesh {
  std::string name;
  Stream<glm::vec3> positions;
  Stream<glm::vec3> normals;   // unit length, one per position
  Stream<glm::vec4> tangents;  // xyz tangent, w bitangent sign (glTF convention); or empty
  Stream<glm::vec2> uvs;       // or empty
  Stream<glm::vec4> colors;    // COLOR_0, multiplied into the base colour; or empty
  Stream<uint32_t> indices;    // size is a multiple of 3
  uint32_t material = 0;       // index into Scene::materials
  bool hasTangents = false;    // false: tangents were generated (or are arbitrary)
  // Set where the mesh tessellates a sphere of this radius about the object's origin: the ray
  // tracer intersects the sphere itself (exact normals and silhouettes).
  std::optional<float> sphereRadius;

  size_t vertexCount() const { return positions.size(); }
  glm::vec4 tangent(size_t v) const { return tangents.empty() ? kDefaultTangent : tangents[v]; }
  glm::vec2 uv(size_t v) const { return uvs.empty() ? kDefaultUv : uvs[v]; }
  glm::vec4 color(size_t v) const { return colors.empty() ? kDefaultColor : colors[v]; }
};

// Decoded 8-bit RGBA texels; colour spaces are decided by the material slot that uses it.
struct Texture {
  std::string name;
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba8;
  // glTF sampler: filter/wrap as Vulkan-independent enums.
  enum class Filter { Nearest, Linear } magFilter = Filter::Linear, minFilter = Filter::Linear;
  bool mipmaps = true;
  enum class Wrap { Repeat, MirroredRepeat, ClampToEdge } wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
};

struct TextureRef {
  int32_t texture = -1;  // index into Scene::textures, -1 for none
  uint32_t texCoord = 0;
  float scale = 1.0f;  // normalTexture.scale
};

// glTF metallic-roughness material; every BRDF maps it onto its own parameters (docs/brdfs.md).
struct Material {
  std::string name;
  glm::vec4 baseColor{0.8f, 0.8f, 0.8f, 1.0f};  // linear
  float metallic = 0.0f;
  float roughness = 0.5f;    // perceptual roughness, alpha = roughness^2
  glm::vec3 emissive{0.0f};  // linear, emissive_strength already applied
  glm::vec3 ambient{0.0f};   // k_a, the ambient reflectance (docs/brdfs.md, "Ambient")
  TextureRef baseColorTexture, metallicRoughnessTexture, normalTexture, emissiveTexture;
  bool doubleSided = false;
  // KHR_materials_transmission and KHR_materials_ior: the share of the dielectric part that light
  // passes through (the ray tracer refracts it), and the index of refraction (0: infinite, a mirror).
  float transmission = 0.0f;
  float ior = 1.5f;
  enum class AlphaMode { Opaque, Mask, Blend } alphaMode = AlphaMode::Opaque;
  float alphaCutoff = 0.5f;
};

// One placement of a mesh in the world.
struct Instance {
  uint32_t mesh = 0;
  glm::mat4 transform{1.0f};  // object to world
  std::string node;           // the glTF node name, for messages
  int32_t material = -1;      // >= 0: replaces the mesh's material (built-in scenes, sweeps)
  // Whether the transform mirrors (a negative determinant): glTF's front faces are then the
  // clockwise ones, and the bitangent's cross product turns.
  bool mirrored() const { return glm::determinant(glm::mat3(transform)) < 0.0f; }
};

struct Camera {
  std::string name;
  enum class Type { Perspective, Orthographic } type = Type::Perspective;
  glm::mat4 cameraToWorld{1.0f};     // camera looks down -z, y up (glTF convention)
  float yfov = glm::radians(45.0f);  // perspective, radians
  std::optional<float> aspect;       // from the file; the renderer uses the output size
  float xmag = 1.0f, ymag = 1.0f;    // orthographic half extents
  float znear = 0.05f;
  std::optional<float> zfar;  // none: infinite (perspective)
};

// KHR_lights_punctual units: directional in lux (W/m^2 here), point and spot in candela (W/sr).
struct Light {
  std::string name;
  enum class Type { Directional, Point, Spot } type = Type::Point;
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
  glm::vec3 position{0.0f};                // world, point and spot
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // world, the direction the light travels
  std::optional<float> range;              // none: infinite
  float innerConeAngle = 0.0f;             // spot, radians
  float outerConeAngle = glm::radians(45.0f);
};

struct Bounds {
  glm::vec3 min{0.0f}, max{0.0f};
  bool empty() const { return min.x > max.x; }
};

struct Scene {
  std::string name;  // file name or built-in name, for messages and EXR headers
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<Instance> instances;
  std::vector<Camera> cameras;
  std::vector<Light> lights;
  glm::vec3 ambientLight{0.0f};       // I_a, the ambient ("fake global") light, radiance
  std::vector<std::string> warnings;  // non-fatal notes from the loader, printed by the CLI
  uint64_t mappedBytes = 0;           // the loader's files, where they were mapped rather than read

  Bounds worldBounds() const;
  // The material an instance is drawn with, or nullptr when its index is out of range.
  const Material* materialOf(const Instance& instance) const;
};

}  // namespace shadelab
