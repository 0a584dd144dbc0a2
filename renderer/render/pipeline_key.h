// The key of one raster pipeline: everything that makes it differ from another (the variant, the
// colour format, what the scene's materials need, the constants every draw of the scene shares,
// the draw group's factors and the viewpoint). It is the pipeline cache's key, and it produces the
// shaders' defines and the pipeline's specialisation constants.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <vulkan/vulkan_raii.hpp>

#include "brdf/model_glsl.h"
#include "common/shared_layout.h"
#include "render/variant.h"
#include "scene/scene.h"
#include "vk/specialization.h"

namespace shadelab {

class Context;
struct GpuScene;

// What a scene's materials need from the raster shaders; each is a define.
struct SceneFeatures {
  bool materialInputs = false;  // textures or vertex colours: interpolate uv and COLOR_0 per pixel
  bool alphaMask = false;       // cut-outs: the fragment shader may discard, so no early depth test
  uint32_t bakedLights = 0;     // lights lit from specialisation constants, at most SL_MAX_BAKED_LIGHTS
  bool tangentFrame = true;     // the model reads X or Y, or a normal map bends N: interpolate tangents
  bool doubleSided = true;      // a double-sided material: back faces are drawn, their normal flipped
  bool operator==(const SceneFeatures&) const = default;
};

// Where the values a pass shares come from: the viewpoint, the first SL_MAX_BAKED_LIGHTS lights
// and each draw group's metallic and roughness factors.
// - Baked: specialisation constants. llvmpipe then folds them (and the branches on them) as if
//   written into the shader, and it runs both sides of every other branch; the price is a
//   pipeline per viewpoint and draw group.
// - Plain: read from the frame, light and instance buffers, as a GPU reads them well; one pipeline
//   serves every viewpoint and instance.
enum class BakePolicy { Baked, Plain };

// Baked on a CPU device (lavapipe), plain elsewhere.
BakePolicy bakePolicyFor(const Context& ctx);

// (constant id, 32-bit value), ids from common/shared_layout.h.
using ConstantList = std::vector<std::pair<uint32_t, uint32_t>>;

struct RasterPipelineKey {
  Variant variant;
  vk::Format colorFormat = vk::Format::eR32G32B32A32Sfloat;
  bool accumulate = false;  // adds its samples to the target (blending), several passes per image
  bool aovPass = false;     // raster/aov.frag into the AOV targets (RasterRenderer::kAovFormats)
  uint32_t samples = 1;     // rasterization samples: 4 for a multisampled pass (RenderOptions::msaa)
  SceneFeatures features;
  // What every draw of the scene shares, as constants under either policy: the light count, the
  // parameters' {map} tags and their shared fixed values; with BakePolicy::Baked the first lights.
  ConstantList sceneConstants;
  std::optional<glm::vec2> factors;  // the draw group's metallic and roughness (Baked)
  std::optional<glm::vec4> viewer;   // the viewpoint, as SL_SPEC_VIEWER (Baked)
  bool operator==(const RasterPipelineKey&) const = default;

  // The defines of mesh.vert and mesh.frag: the shader modules depend on these alone (and the model).
  CompileDefines defines() const;
  SpecializationConstants constants() const;
};

struct RasterPipelineKeyHash {
  size_t operator()(const RasterPipelineKey& key) const;
};

// What the scene's materials and the model need (SceneFeatures), with `bakedLights` lights baked.
SceneFeatures sceneFeatures(const Scene& scene, const BrdfModel& model, uint32_t bakedLights);

// The constants every draw of an uploaded scene shares (RasterPipelineKey::sceneConstants):
// perInstance as given to uploadScene; its lights only under BakePolicy::Baked.
ConstantList sceneConstants(const GpuScene& scene, const BrdfModel& model, const std::vector<ParamValues>& perInstance,
                            BakePolicy policy);
// The same from the scene's lights and how many of them to bake (the ray tracer's, which has no
// GpuScene).
ConstantList sceneConstants(std::span<const gpu::GpuLight> lights, size_t baked, const BrdfModel& model,
                            const std::vector<ParamValues>& perInstance);

// The viewpoint as SL_SPEC_VIEWER and GpuFrame::viewer hold it: V at P is normalize(xyz - w P).
glm::vec4 viewerOf(const Camera& camera);

}  // namespace shadelab
