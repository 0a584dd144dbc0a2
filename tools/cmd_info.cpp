// shadelab info SCENE: what a scene file holds, as the renderer will see it (meshes, triangles,
// materials, textures, cameras, lights, bounds, the loader's warnings). No GPU needed.
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "error.h"
#include "options.h"
#include "scene/builtin.h"
#include "scene/gltf.h"

namespace shadelab {
namespace {

struct InfoArgs {
  std::string scene;
  int scene_index = -1;
  bool verbose = false;
};

const char* alphaName(Material::AlphaMode m)
{
  return m == Material::AlphaMode::Opaque ? "OPAQUE" : m == Material::AlphaMode::Mask ? "MASK" : "BLEND";
}

void runInfo(const InfoArgs& a)
{
  Scene scene;
  if (a.scene == "default") {
    scene = makeDefaultScene();
  } else {
    const std::string ext = std::filesystem::path(a.scene).extension().string();
    if (ext != ".gltf" && ext != ".glb" && ext != ".GLTF" && ext != ".GLB")
      throw UsageError(a.scene + ": expected a .gltf or .glb file (or 'default')");
    checkInputFile("SCENE", a.scene);
    GltfOptions options;
    if (a.scene_index >= 0) options.scene = a.scene_index;
    scene = loadGltf(a.scene, options);
  }

  size_t triangles = 0, drawn = 0, vertices = 0;
  for (const Mesh& m : scene.meshes) {
    triangles += m.indices.size() / 3;
    vertices += m.vertexCount();
  }
  for (const Instance& i : scene.instances)
    drawn += scene.meshes[i.mesh].indices.size() / 3;

  std::printf("scene      %s\n", scene.name.c_str());
  std::printf("meshes     %zu (%zu triangles, %zu vertices)\n", scene.meshes.size(), triangles, vertices);
  std::printf("instances  %zu (%zu triangles drawn)\n", scene.instances.size(), drawn);
  for (size_t i = 0; i < scene.meshes.size() && (a.verbose || i < 20); ++i) {
    const Mesh& m = scene.meshes[i];
    std::printf("  mesh %zu  %-32s %8zu triangles  material %u%s\n", i, m.name.c_str(), m.indices.size() / 3, m.material,
                m.hasTangents || m.tangents.empty() ? "" : "  (tangents generated)");
  }
  if (!a.verbose && scene.meshes.size() > 20) std::printf("  ... (%zu more; -v lists all)\n", scene.meshes.size() - 20);

  std::printf("materials  %zu\n", scene.materials.size());
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    std::printf(
      "  material %zu  %-24s base (%.3g %.3g %.3g %.3g) metallic %.3g roughness %.3g emissive (%.3g %.3g %.3g) %s%s%s%s\n", i,
      m.name.c_str(), m.baseColor.r, m.baseColor.g, m.baseColor.b, m.baseColor.a, m.metallic, m.roughness, m.emissive.r,
      m.emissive.g, m.emissive.b, alphaName(m.alphaMode), m.doubleSided ? " double-sided" : "",
      m.baseColorTexture.texture >= 0 ? " base-texture" : "", m.normalTexture.texture >= 0 ? " normal-map" : "");
  }
  std::printf("textures   %zu\n", scene.textures.size());
  for (size_t i = 0; i < scene.textures.size(); ++i)
    std::printf("  texture %zu  %-24s %u x %u\n", i, scene.textures[i].name.c_str(), scene.textures[i].width,
                scene.textures[i].height);

  std::printf("cameras    %zu%s\n", scene.cameras.size(), scene.cameras.empty() ? " (the default camera frames the bounds)" : "");
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    const Camera& c = scene.cameras[i];
    const glm::vec3 p(c.cameraToWorld[3]), f = -glm::vec3(c.cameraToWorld[2]);
    if (c.type == Camera::Type::Perspective)
      std::printf("  camera %zu  %-24s perspective  yfov %.4g rad  at (%.4g %.4g %.4g) looking (%.3g %.3g %.3g)\n", i,
                  c.name.c_str(), c.yfov, p.x, p.y, p.z, f.x, f.y, f.z);
    else
      std::printf("  camera %zu  %-24s orthographic  xmag %.4g ymag %.4g  at (%.4g %.4g %.4g) looking (%.3g %.3g %.3g)\n", i,
                  c.name.c_str(), c.xmag, c.ymag, p.x, p.y, p.z, f.x, f.y, f.z);
  }
  std::printf("lights     %zu%s\n", scene.lights.size(), scene.lights.empty() ? " (the default light rig is used)" : "");
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    const char* type = l.type == Light::Type::Directional ? "directional" : l.type == Light::Type::Point ? "point" : "spot";
    std::printf("  light %zu  %-24s %-11s intensity %.4g %s  colour (%.3g %.3g %.3g)", i, l.name.c_str(), type, l.intensity,
                l.type == Light::Type::Directional ? "lux" : "cd", l.color.r, l.color.g, l.color.b);
    if (l.type != Light::Type::Directional) std::printf("  at (%.4g %.4g %.4g)", l.position.x, l.position.y, l.position.z);
    if (l.type != Light::Type::Point) std::printf("  dir (%.3g %.3g %.3g)", l.direction.x, l.direction.y, l.direction.z);
    if (l.range) std::printf("  range %.4g", *l.range);
    if (l.type == Light::Type::Spot) std::printf("  cone %.4g..%.4g rad", l.innerConeAngle, l.outerConeAngle);
    std::printf("\n");
  }
  const Bounds b = scene.worldBounds();
  if (b.empty())
    std::printf("bounds     empty\n");
  else
    std::printf("bounds     (%.4g %.4g %.4g) .. (%.4g %.4g %.4g)\n", b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z);
  for (const std::string& w : scene.warnings)
    std::printf("warning    %s\n", w.c_str());
}

}  // namespace

void addInfoCommand(CLI::App& app)
{
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "Describe a scene: meshes, triangles, materials, cameras, lights, bounds");
  cmd->add_option("SCENE", args->scene, "A .gltf or .glb file, or 'default' for the built-in scene")->required();
  cmd->add_option("--scene", args->scene_index, "Which glTF scene (default: the file's own default)");
  cmd->add_flag("-v,--verbose", args->verbose, "List every mesh");
  cmd->callback([args] { runInfo(*args); });
}

}  // namespace shadelab
