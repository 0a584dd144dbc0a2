// The raster pass: draws a GpuScene into an offscreen HDR colour target with depth, at any
// (model, shading, interpolation) variant, and reads the linear radiance back.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <span>
#include <unordered_map>

#include "render/aov.h"
#include "render/camera.h"
#include "render/draw_groups.h"
#include "render/gpu_scene.h"
#include "render/loop_report.h"
#include "render/measured_buffer.h"
#include "render/pipeline_key.h"
#include "render/pixel_filter.h"
#include "render/pixel_region.h"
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
  // Anti-aliasing (docs/sampling.md): this many passes, each with the pixels' sample at another
  // sub-pixel offset, summed with the filter's weights in an RGBA32F target.
  uint32_t samplesPerPixel = 1;
  PixelFilter filter = PixelFilter::Gaussian;
  uint32_t seed = 0;  // of the sample pattern
  AovSet aovs = 0;    // the auxiliary layers to render (RenderedImage::aovs)
  // 4 samples with the box filter are one 4x multisampled pass where the device has 4 samples
  // (RasterRenderer::multisamples; docs/sampling.md, "MSAA"); false: always the passes. `render`
  // allows it on GPUs only, the benchmark's frame loop everywhere.
  bool allowMsaa = true;
  // Only these pixels (inside width x height), drawn under a scissor and returned alone: the
  // RenderedImage is the region's size. Its pixels equal the whole image's.
  std::optional<PixelRegion> region;
  Variant variant() const { return {shading, interpolation, output, nativeMath}; }
};

struct RenderedImage {
  uint32_t width = 0, height = 0;
  // Linear radiance, row 0 at the top, alpha the pixel's coverage (1 where covered; between 0 and 1
  // at anti-aliased edges): in `rgba` for an RGBA32F target (every anti-aliased render), in
  // `rgbaHalf` (IEEE half bits, non-finite values already replaced) for RGBA16F, so half output
  // goes to the EXR without a round trip through float.
  HostVector<float> rgba;
  HostVector<uint16_t> rgbaHalf;
  uint32_t nonFiniteCount = 0;            // pixels whose lighting had a NaN or Inf replaced by 0
  AovImage aovs;                          // the layers of RenderOptions::aovs (empty without)
  std::optional<double> gpuMilliseconds;  // timestamp queries around the pass, when supported
  glm::vec4 at(uint32_t x, uint32_t y) const;
};

struct FrameTiming {
  double cpuMilliseconds = 0.0;           // submit to fence signalled, on the host
  std::optional<double> gpuMilliseconds;  // timestamp queries around the pass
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

  // Builds (or finds) the pipelines render(camera, options) draws with, without drawing; returns
  // the seconds it took.
  double preparePipeline(const Camera& camera, const RenderOptions& options);

  // Under BakePolicy::Baked instances are drawn in groups of equal metallic and roughness factors,
  // each with its own pipeline in which the two are constants. A scene with more distinct pairs
  // than this (the next setScene) is drawn as one group that reads them per draw. Default 4.
  void setMaxFactorGroups(uint32_t groups) { maxFactorGroups_ = groups; }
  // A pass ends its rendering and begins it again on what it drew after this many triangles
  // (131072 on CPU devices, whose binning memory grows with a rendering's triangles; else none).
  void setTrianglesPerRendering(uint64_t triangles) { trianglesPerRendering_ = triangles; }
  uint64_t trianglesPerRendering() const { return trianglesPerRendering_; }

  // Whether the viewpoint, the first lights and the draw groups' factors are baked into the
  // pipelines (the next setScene). Default: bakePolicyFor(ctx).
  void setBakePolicy(BakePolicy policy) { policy_ = policy; }
  BakePolicy bakePolicy() const { return policy_; }

  // Whether `options` render as one 4x multisampled pass instead of 4 supersampling passes.
  bool multisamples(const RenderOptions& options) const;

  const GpuScene& gpuScene() const { return *scene_; }
  uint32_t pipelinesBuilt() const { return pipelinesBuilt_; }
  uint32_t drawGroups() const { return uint32_t(groups_.size()); }  // pipelines per variant

private:
  struct Targets;
  struct FrameLoop;
  // How render(options) draws the image: its passes' samples (one at the centre when multisampled),
  // whether they blend onto the target, and the target's format (RGBA32F where they blend).
  struct ImagePasses {
    bool multisampled = false;
    bool accumulate = false;
    vk::Format format{};
    std::vector<PassSample> samples;
  };
  ImagePasses imagePasses(const RenderOptions& options) const;
  struct Modules {
    vk::raii::ShaderModule vertex{nullptr}, fragment{nullptr};
  };
  void writeSceneSet();
  void writeMaterialSets();
  // One set per mesh: its index and position streams, which flat shading pulls its corners from.
  void writeMeshSets();
  void writeFrameConstants(const Camera& camera, const RenderOptions& options);
  // How recorded passes end: more passes follow in another submission, nothing more (the frame
  // loop), a copy of `color` into readbackTo, or `color` made readable by the host (an image over
  // host memory).
  enum class PassEnd { More, None, Copy, HostRead };
  // Records `passes` (one per sample; `first`: they begin the image) into `colors` (the image, or
  // the AOV pass's targets), ending with `end` (a copy of colors[k] into readbackTo[k]).
  // `multisampled`: drawn into the 4x targets and resolved into colors[0].
  void recordPasses(vk::CommandBuffer cmd, const std::vector<vk::Pipeline>& pipes, const RenderOptions& options,
                    std::span<const Image* const> colors, std::span<const PassSample> passes, bool first, PassEnd end,
                    std::span<const vk::Buffer> readbackTo, bool multisampled = false);
  // Records and submits `samples` a few passes per submission, each waited on within the device
  // timeout, the last ending with `end`.
  void submitPasses(const std::vector<vk::Pipeline>& pipes, const RenderOptions& options, std::span<const Image* const> colors,
                    std::span<const PassSample> samples, PassEnd end, std::span<const vk::Buffer> readbackTo, bool multisampled);
  // One pass's draws, every pixel's sample at `sample`.
  // `resume`, where given, ends the rendering and begins it again on what was drawn, every
  // trianglesPerRendering() triangles.
  void recordDraws(vk::CommandBuffer cmd, const std::vector<vk::Pipeline>& pipes, bool pulled, const PassSample& sample,
                   vk::Rect2D area, const std::function<void()>& resume = {});
  // The AOV layers (raster/aov.frag) at the same samples, after the image's passes.
  AovImage renderAovs(const Camera& camera, const RenderOptions& options, std::vector<PassSample> samples);
  std::optional<double> readTimestamps() const;
  // The pipelines of a pass, one per draw group (built where missing).
  std::vector<vk::Pipeline> pipelines(const Variant& variant, vk::Format colorFormat, bool accumulate, const Camera& camera,
                                      bool aovPass = false, uint32_t samples = 1);
  // The pipelines of the image's passes.
  std::vector<vk::Pipeline> imagePipelines(const RenderOptions& options, const ImagePasses& passes, const Camera& camera);
  // The shader modules of a key's defines (compiled where missing). Throws Error with the log.
  const Modules& modules(const RasterPipelineKey& key);
  // The depth target, the colour target too when `color`, and the 4x ones when `multisampled`.
  void ensureTargets(uint32_t width, uint32_t height, vk::Format colorFormat, bool color, bool multisampled = false);

  const Context& ctx_;
  BakePolicy policy_;
  vk::raii::DescriptorSetLayout setLayout_{nullptr};
  vk::raii::DescriptorSetLayout materialSetLayout_{nullptr};
  vk::raii::DescriptorSetLayout meshSetLayout_{nullptr};
  vk::raii::PipelineLayout pipelineLayout_{nullptr};
  vk::raii::DescriptorPool descriptorPool_{nullptr};
  vk::raii::DescriptorSet descriptorSet_{nullptr};
  vk::raii::QueryPool queryPool_{nullptr};
  Buffer frame_;
  LoopReport loops_;         // what the loop guard of the model's code reports (SL_BINDING_BRDF_LOOPS)
  MeasuredBuffer measured_;  // a measured model's table (SL_BINDING_MEASURED)
  std::optional<GpuScene> scene_;
  vk::raii::DescriptorPool materialPool_{nullptr};
  vk::raii::DescriptorSets materialSets_{nullptr};
  std::vector<uint32_t> instanceMaterialSet_;
  vk::raii::DescriptorPool meshPool_{nullptr};
  vk::raii::DescriptorSets meshSets_{nullptr};
  std::vector<uint32_t> meshSet_;  // each mesh's set in meshSets_ (meshes with triangles)
  // Why flat shading cannot draw the scene (a mesh's stream past maxStorageBufferRange), or empty.
  std::string pulledStreamsProblem_;
  // The caches hold one model's modules and pipelines: setScene empties them for another model or
  // when sceneKey_ changes.
  std::optional<BrdfModel> model_;
  RasterPipelineKey sceneKey_;  // what the scene sets: features and sceneConstants
  std::vector<DrawGroup> groups_;
  uint32_t maxFactorGroups_ = 4;
  uint64_t trianglesPerRendering_ = UINT64_MAX;
  std::map<std::pair<CompileDefines, ModelMath>, Modules> modules_;
  std::unordered_map<RasterPipelineKey, vk::raii::Pipeline, RasterPipelineKeyHash> pipelines_;
  uint32_t pipelinesBuilt_ = 0;
  std::unique_ptr<Targets> targets_;
  std::unique_ptr<FrameLoop> loop_;  // recorded against targets_ and pipelines_: declared after them, destroyed first
};

// A raster pipeline's shader stage: mesh.vert or mesh.frag with the model included and `defines`
// (RasterPipelineKey::defines) and its math, or those of a variant and features (the plain policy's viewpoint).
CompileResult compileRasterStage(const BrdfModel& model, bool fragment, const CompileDefines& defines, ModelMath math);
CompileResult compileRasterStage(const BrdfModel& model, bool fragment, const Variant& variant,
                                 const SceneFeatures& features = {});

}  // namespace shadelab
