// The Whitted ray tracer on Vulkan compute (docs/raytrace.md): exact spheres and BVH-traced
// triangles, the local term from the same model code as the raster path, hard shadows, mirror
// reflection weighted by Fresnel, and anti-aliasing by filtered samples per pixel.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <span>

#include "render/loop_report.h"
#include "render/measured_buffer.h"
#include "render/pixel_filter.h"
#include "render/pixel_region.h"
#include "render/raster.h"
#include "render/ray_scene.h"

namespace shadelab {

struct RayRenderOptions {
  uint32_t width = 1920, height = 1080;
  uint32_t samplesPerPixel = 1;  // 1: the pixel's centre
  PixelFilter filter = PixelFilter::Gaussian;
  uint32_t maxDepth = 4;  // ray segments per path: 1 is camera rays only, 2 adds one mirror bounce, ...
  bool shadows = true;
  Output output = Output::Radiance;
  bool nativeMath = false;
  uint32_t seed = 0;  // of the sample pattern
  AovSet aovs = 0;    // the auxiliary layers to render (RenderedImage::aovs)
  // The radiance as half bits in RenderedImage::rgbaHalf (not rgba), as a half EXR takes it; not with aovs.
  bool halfImage = false;
  // Only these pixels (inside width x height); the RenderedImage is the region's size.
  std::optional<PixelRegion> region;
  // Called after each tile with the fraction done.
  std::function<void(double)> progress;
};

// The most maxDepth a render takes.
inline constexpr uint32_t kMaxRayDepth = 64;

// A ray for trace(): origin + t direction, t in (tMin, tMax).
struct Ray {
  glm::vec3 origin{0.0f}, direction{0.0f, 0.0f, -1.0f};
  float tMin = 0.0f, tMax = 3.0e38f;
};

struct RayHit {
  bool hit = false;
  float t = 0.0f;
  glm::vec2 barycentrics{0.0f};
  uint32_t instance = 0;
};

class RayTracer {
public:
  // Scenes of at most `directLimit` primitives (SL_RAY_DIRECT_MAX at most) are traced without their
  // BVH; tests pass 0 to trace every scene through it. `instancing` chooses between one BVH and two
  // levels (buildRayScene); a scene traced in two levels is never traced directly.
  explicit RayTracer(const Context& ctx, uint32_t directLimit = SL_RAY_DIRECT_MAX, Instancing instancing = Instancing::Auto);
  ~RayTracer();
  RayTracer(const RayTracer&) = delete;
  RayTracer& operator=(const RayTracer&) = delete;

  // Builds the BVH and uploads the scene; the model's program is built at the first render.
  // Throws Error when a buffer exceeds the device's maxStorageBufferRange.
  void setScene(const Scene& scene, const BrdfModel& model, const std::vector<ParamValues>& perInstance);

  // Renders from `camera` into RGBA32F (alpha: the filtered coverage). Throws Error when the
  // model does not compile or the device does not finish a tile within its timeout, UsageError on
  // options out of range.
  RenderedImage render(const Camera& camera, const RayRenderOptions& options);

  // The closest hit (or with anyHit any hit) of each ray against the scene's BVH.
  std::vector<RayHit> trace(std::span<const Ray> rays, bool anyHit = false);

  const RayScene& rayScene() const { return scene_; }
  // Whether every ray tests every primitive, without the BVH: scenes of at most SL_RAY_DIRECT_MAX
  // primitives (docs/raytrace.md).
  bool tracesDirectly() const;

private:
  struct Programs;
  void uploadTextures(const Scene& scene);
  const Context& ctx_;
  uint32_t directLimit_;
  Instancing instancing_;
  LoopReport loops_;
  MeasuredBuffer measured_;  // a measured model's table (SL_BINDING_MEASURED)
  RayScene scene_;
  std::optional<BrdfModel> model_;
  uint32_t paramsPerSet_ = 0;
  uint32_t lightCount_ = 0;
  bool modelLoops_ = false;  // the model's code has loops (guarded: LoopReport)
  Buffer nodes_, primitives_, vertices_, instances_, lights_, params_, direct_;
  vk::raii::BufferView nodeView_{nullptr}, primitiveView_{nullptr}, primitiveIdView_{nullptr};
  vk::raii::BufferView vertexView_{nullptr}, instanceView_{nullptr}, instanceUintView_{nullptr}, paramView_{nullptr};
  vk::raii::BufferView directView_{nullptr}, directIdView_{nullptr};
  Buffer records_;  // two levels: the top BVH's records
  vk::raii::BufferView recordView_{nullptr}, recordIdView_{nullptr};
  gpu::GpuRayDirect directPrimitives_{};  // what direct_ holds
  Buffer lightCells_, lightGrids_;        // the lights' candidates (render/ray_culling.h)
  vk::raii::BufferView lightCellView_{nullptr};
  uint32_t lightCellSide_ = 1;
  Buffer sphereCells_;  // the candidates of mirror rays off a sphere (render/ray_culling.h)
  vk::raii::BufferView sphereCellView_{nullptr};
  // Per direct triangle the normal its mirror rays reflect about where it is a plane mirror, or 0.
  std::vector<glm::vec3> mirrorNormals_;
  Buffer texels_, textures_, instanceTextures_;
  vk::raii::BufferView texelView_{nullptr}, textureView_{nullptr}, instanceTextureView_{nullptr};
  std::unique_ptr<Programs> programs_;
};

}  // namespace shadelab
