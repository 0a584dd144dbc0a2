// The raster pass: draws a GpuScene into an offscreen HDR colour target with depth, at any
// (model, shading, interpolation) variant, and reads the linear radiance back.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <tuple>

#include "render/camera.h"
#include "render/gpu_scene.h"
#include "render/variant.h"
#include "shader/compiler.h"

namespace shadelab {

struct RenderOptions {
  uint32_t width = 1920, height = 1080;
  Shading shading = Shading::Phong;
  Interpolation interpolation = Interpolation::Perspective;
  Output output = Output::Radiance;
  // RGBA32F keeps full float precision (tests, --exr-type float); RGBA16F halves the memory.
  vk::Format colorFormat = vk::Format::eR32G32B32A32Sfloat;
  bool nativeMath = false;  // Variant::nativeMath
  Variant variant() const { return {shading, interpolation, output, nativeMath}; }
};

struct RenderedImage {
  uint32_t width = 0, height = 0;
  // Linear radiance, row 0 at the top, alpha 1 where covered: in `rgba` for an RGBA32F target, in
  // `rgbaHalf` (IEEE half bits, non-finite values already replaced) for RGBA16F, so half output
  // goes to the EXR without a round trip through float.
  HostVector<float> rgba;
  HostVector<uint16_t> rgbaHalf;
  uint32_t nonFiniteCount = 0;      // pixels whose lighting had a NaN or Inf replaced by 0
  std::optional<double> gpuMilliseconds;  // timestamp queries around the pass, when supported
  glm::vec4 at(uint32_t x, uint32_t y) const;
};

struct FrameTiming {
  double cpuMilliseconds = 0.0;           // submit to fence signalled, on the host
  std::optional<double> gpuMilliseconds;  // timestamp queries around the pass
};

// What a scene's materials need from the raster shaders; pipelines specialise on it.
struct SceneFeatures {
  bool materialInputs = false;  // textures or vertex colours: interpolate uv and COLOR_0 per pixel
  bool alphaMask = false;       // cut-outs: the fragment shader may discard, so no early depth test
  uint32_t bakedLights = 0;     // lights lit from specialisation constants, at most SL_MAX_BAKED_LIGHTS
  bool tangentFrame = true;     // the model reads X or Y, or a normal map bends N: interpolate tangents
  bool doubleSided = true;      // a double-sided material: back faces are drawn, their normal flipped
  bool operator==(const SceneFeatures&) const = default;
};

class RasterRenderer {
public:
  explicit RasterRenderer(const Context& ctx);
  ~RasterRenderer();
  RasterRenderer(const RasterRenderer&) = delete;
  RasterRenderer& operator=(const RasterRenderer&) = delete;

  // Uploads the scene and selects the model; pipelines are built when a variant is first drawn.
  void setScene(const Scene& scene, const BrdfModel& model, const std::vector<ParamValues>& perInstance);

  // Renders the scene from `camera`. Throws Error when the model's GLSL does not compile (with
  // its file:line) or the size exceeds the device's limits.
  RenderedImage render(const Camera& camera, const RenderOptions& options);

  // For benchmarks: records the pass once (no readback), then submitFrame replays it and waits.
  // Nothing is allocated or recorded per frame.
  void prepareFrameLoop(const Camera& camera, const RenderOptions& options);
  FrameTiming submitFrame();

  // Builds (or finds) the pipelines of a variant for a viewpoint without drawing; returns the
  // seconds it took.
  double preparePipeline(const Camera& camera, const Variant& variant, vk::Format colorFormat);

  // Instances are drawn in groups of equal metallic and roughness factors, each with its own
  // pipeline in which the two are constants. A scene with more distinct pairs than this (the next
  // setScene) is drawn as one group that reads them per draw. Default 4.
  void setMaxFactorGroups(uint32_t groups) { maxFactorGroups_ = groups; }

  const GpuScene& gpuScene() const { return *scene_; }
  uint32_t pipelinesBuilt() const { return pipelinesBuilt_; }
  uint32_t drawGroups() const { return uint32_t(groupInstances_.size()); }  // pipelines per variant

private:
  struct Targets;
  struct FrameLoop;
  void writeFrameConstants(const Camera& camera, const RenderOptions& options);
  // How a pass ends: nothing more (the frame loop), a copy of `color` into readbackTo, or `color`
  // made readable by the host (an image over host memory).
  enum class PassEnd { None, Copy, HostRead };
  void recordPass(vk::CommandBuffer cmd, const std::vector<vk::raii::Pipeline>& pipes, const RenderOptions& options, const Image& color,
                  PassEnd end, vk::Buffer readbackTo = nullptr);
  std::optional<double> readTimestamps() const;
  using Key = std::pair<Variant, vk::Format>;
  // A variant's shader modules and its pipelines, one per draw group, for the viewpoint `viewer`
  // (SL_SPEC_VIEWER): another viewpoint rebuilds the pipelines, not the modules.
  struct VariantPipelines {
    vk::raii::ShaderModule vertex{nullptr}, fragment{nullptr};
    glm::vec4 viewer{0.0f};
    std::vector<vk::raii::Pipeline> groups;
  };
  const std::vector<vk::raii::Pipeline>& pipelines(const Variant& variant, vk::Format colorFormat, const Camera& camera);
  // The depth target, and the colour target too when `color`.
  void ensureTargets(uint32_t width, uint32_t height, vk::Format colorFormat, bool color);

  const Context& ctx_;
  vk::raii::DescriptorSetLayout setLayout_{nullptr};
  vk::raii::DescriptorSetLayout materialSetLayout_{nullptr};
  vk::raii::PipelineLayout pipelineLayout_{nullptr};
  vk::raii::DescriptorPool descriptorPool_{nullptr};
  vk::raii::DescriptorSet descriptorSet_{nullptr};
  vk::raii::QueryPool queryPool_{nullptr};
  Buffer frame_;
  std::optional<GpuScene> scene_;
  vk::raii::DescriptorPool materialPool_{nullptr};
  vk::raii::DescriptorSets materialSets_{nullptr};
  std::vector<uint32_t> instanceMaterialSet_;
  std::optional<BrdfModel> model_;
  SceneFeatures features_;
  // Specialisation constants of every pipeline: (constant id, 32-bit value), ids from
  // common/shared_layout.h.
  std::vector<std::pair<uint32_t, uint32_t>> specialization_;
  // Per draw group: its instances in draw order, and its factors (none: read per draw).
  std::vector<std::vector<uint32_t>> groupInstances_;
  std::vector<std::optional<glm::vec2>> groupFactors_;
  uint32_t maxFactorGroups_ = 4;
  std::map<Key, VariantPipelines> pipelines_;
  uint32_t pipelinesBuilt_ = 0;
  std::unique_ptr<Targets> targets_;
  std::unique_ptr<FrameLoop> loop_;  // recorded against targets_: declared after it, destroyed first
};

// The raster pipelines' shader stage for a variant: mesh.vert or mesh.frag with the model included.
CompileResult compileRasterStage(const BrdfModel& model, bool fragment, const Variant& variant,
                                 const SceneFeatures& features = {});

}  // namespace shadelab
