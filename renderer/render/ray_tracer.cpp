#include "render/ray_tracer.h"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstring>
#include <map>

#include "brdf/compat.h"
#include "brdf/model_glsl.h"
#include "common/material_map.h"
#include "error.h"
#include "render/camera.h"
#include "render/pipeline_key.h"
#include "render/ray_culling.h"
#include "shader/compiler.h"
#include "vk/compute.h"

namespace shadelab {

namespace {

// A tile's width and height: one submission, waited on with the device timeout, then progress. Each
// submission costs lavapipe some 6 ms beyond the shader's work, so a tile takes up to 4M samples
// (about a second on lavapipe), at least 16k pixels, and at most `maxPixels` (its buffers' limit):
// whole rows of up to 2048 pixels, in bands of equal height (docs/raytrace.md).
glm::uvec2 tileSize(uint32_t width, uint32_t height, uint32_t samplesPerPixel, uint64_t maxPixels)
{
  const uint64_t wanted = std::max<uint64_t>((uint64_t(1) << 22) / samplesPerPixel, 1u << 14);
  const uint64_t pixels = std::max<uint64_t>(std::min(wanted, maxPixels), 1);
  const uint32_t w = uint32_t(std::min<uint64_t>({width, 2048, pixels}));
  const uint64_t rows = std::max<uint64_t>(pixels / w, 1), bands = (height + rows - 1) / rows;
  return {w, uint32_t((height + bands - 1) / bands)};
}

// Samples one dispatch takes: lavapipe ends a loop nest silently after 65535 iterations, counted over
// all its loops, and a sample nests the path's segments, a trace per segment and light, and each
// trace's loops: its node and leaf loops, estimated at 8 per BVH level, or without a BVH one
// iteration per primitive. The samples are kept to half the limit; more samples per dispatch spare
// the tile's sums a load and a store per sample.
// The other half of lavapipe's limit is the model's loops' (SL_BRDF_LOOP_LIMIT in ray/raytrace.comp,
// shaders/common/loop_guard.glsl), whose count is per invocation over all its samples. So a model
// with loops takes one sample per dispatch.
uint32_t samplesPerDispatch(uint32_t maxDepth, uint32_t lights, uint32_t perTrace, bool modelLoops)
{
  if (modelLoops) return 1;
  const uint64_t perSample = uint64_t(maxDepth) * (1 + lights) * std::max(perTrace, 1u);
  return uint32_t(std::clamp<uint64_t>(32768 / perSample, 1, 16));
}

// Whether the device's subgroups can traverse as packets (SL_RAY_PACKETS): vote and arithmetic
// operations in compute shaders.
bool packetsFor(const Context& ctx)
{
  const auto chain = ctx.physicalDevice().getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceSubgroupProperties>();
  const auto& sub = chain.get<vk::PhysicalDeviceSubgroupProperties>();
  using F = vk::SubgroupFeatureFlagBits;
  return (sub.supportedStages & vk::ShaderStageFlagBits::eCompute) && (sub.supportedOperations & F::eVote) &&
         (sub.supportedOperations & F::eArithmetic);
}

// What a render program is compiled for besides the scene: the model's math, whether it writes
// AOVs, and the render's shadow rays, output, pixel filter (SL_RAY_CENTRE_ONLY for one sample),
// projection and whether a tile takes one dispatch, which are specialisation constants so that
// llvmpipe folds the branches on them.
struct ProgramKey {
  ModelMath math;
  bool aovs, shadows;
  uint32_t output;
  int32_t filter;
  bool perspective, onePass;
  bool halfImage;
  auto operator<=>(const ProgramKey&) const = default;
};

// What the scene gives the programs.
struct RayProgramScene {
  bool refraction = false;     // a material transmits
  bool textured = false;       // a material has a texture
  bool alphaMask = false;      // a material's alphaMode is MASK
  bool flatTriangles = false;  // every triangle's vertices share one normal, tangent and colour
  ConstantList constants;
  bool spheres = true, triangles = true;  // the scene has them (SL_RAY_SPHERES, SL_RAY_TRIANGLES)
  // Traced without the BVH (SL_RAY_DIRECT): at most SL_RAY_DIRECT_MAX primitives.
  bool direct = false;
  uint32_t directSpheres = 0, directTriangles = 0;
  bool instanced = false;    // two levels (SL_RAY_INSTANCED)
  bool worldRecord = false;  // and one of its records is the world's (SL_RAY_WORLD_RECORD)
};

// Whether the three vertices of every triangle hold one normal, tangent and colour, bit for bit:
// the shader then reads them from the first alone, with the same result.
bool flatTriangles(const RayScene& rays)
{
  auto same = [](const gpu::GpuRayVertex& x, const gpu::GpuRayVertex& y) {
    return std::memcmp(&x.normal, &y.normal, 3 * sizeof(float)) == 0 &&
           std::memcmp(&x.tangent, &y.tangent, sizeof(glm::vec4)) == 0 && std::memcmp(&x.color, &y.color, sizeof(glm::vec4)) == 0;
  };
  return std::all_of(rays.primitives.begin(), rays.primitives.end(), [&](const gpu::GpuRayPrimitive& p) {
    return p.ids.y == SL_RAY_SPHERE ||
           (same(rays.vertices[p.ids.y], rays.vertices[p.ids.z]) && same(rays.vertices[p.ids.y], rays.vertices[p.ids.w]));
  });
}

// Both programs' defines: the traversal's.
CompileOptions rayCompileOptions(const Context& ctx, const RayProgramScene& scene)
{
  CompileOptions options;
  options.defines.emplace_back("SL_RAY_PACKETS", packetsFor(ctx) ? "1" : "0");
  options.defines.emplace_back("SL_RAY_DIRECT", scene.direct ? "1" : "0");
  options.defines.emplace_back("SL_RAY_DIRECT_SPHERES", std::to_string(scene.directSpheres));
  options.defines.emplace_back("SL_RAY_DIRECT_TRIANGLES", std::to_string(scene.directTriangles));
  options.defines.emplace_back("SL_RAY_SPHERES", scene.spheres ? "1" : "0");
  options.defines.emplace_back("SL_RAY_TRIANGLES", scene.triangles ? "1" : "0");
  options.defines.emplace_back("SL_RAY_INSTANCED", scene.instanced ? "1" : "0");
  options.defines.emplace_back("SL_RAY_WORLD_RECORD", scene.worldRecord ? "1" : "0");
  return options;
}

// The primitives of a scene of at most `limit` primitives as the direct traversal reads them,
// spheres first.
gpu::GpuRayDirect directPrimitives(const RayScene& scene, uint32_t limit, RayProgramScene& program)
{
  gpu::GpuRayDirect d{};
  program.direct = !scene.instanced() && scene.primitives.size() <= limit;
  if (!program.direct) return d;
  std::vector<uint32_t> order;
  for (int spheres = 1; spheres >= 0; --spheres)
    for (uint32_t i = 0; i < scene.primitives.size(); ++i) {
      const gpu::GpuRayPrimitive& p = scene.primitives[i];
      if ((p.ids.y == SL_RAY_SPHERE) != bool(spheres)) continue;
      if (spheres)
        d.spheres[program.directSpheres++] = p.a;
      else {
        d.triangles[3 * program.directTriangles] = p.a;
        d.triangles[3 * program.directTriangles + 1] = p.b;
        d.triangles[3 * program.directTriangles + 2] = p.c;
        ++program.directTriangles;
      }
      order.push_back(i);
    }
  for (size_t k = 0; k < order.size(); ++k)
    d.ids[k / 4][int(k % 4)] = order[k];
  return d;
}

// The direct traversal's primitives as the culling reads them.
DirectScene directScene(const gpu::GpuRayDirect& primitives, const RayProgramScene& program)
{
  return {primitives, program.directSpheres, program.directTriangles};
}

// The scene's features select the program's code: a transmissive material makes paths branch
// (SL_RAY_REFRACTION), a texture compiles the lookups in (SL_RAY_TEXTURED), an alphaMode MASK
// tests triangle hits against it (SL_RAY_ALPHA_MASK), flat triangles read one vertex's shading
// attributes (SL_RAY_FLAT_TRIANGLES). `constants` holds the light count and the
// parameters' tags and shared values, as the raster path's (sceneConstants), and the kinds of
// primitive that shadow rays can meet (SL_SPEC_RAY_SHADOW_KINDS).
ComputeProgram buildRenderProgram(const Context& ctx, const BrdfModel& model, const ProgramKey& key, const RayProgramScene& scene)
{
  CompileOptions options = rayCompileOptions(ctx, scene);
  options.defines.emplace_back("SL_RAY_ALPHA_MASK", scene.alphaMask ? "1" : "0");
  options.defines.emplace_back("SL_RAY_AOVS", key.aovs ? "1" : "0");
  options.defines.emplace_back("SL_RAY_REFRACTION", scene.refraction ? "1" : "0");
  options.defines.emplace_back("SL_RAY_TEXTURED", scene.textured ? "1" : "0");
  options.defines.emplace_back("SL_RAY_FLAT_TRIANGLES", scene.flatTriangles ? "1" : "0");
  options.virtualFiles.emplace_back("sl_brdf_model.glsl", brdfModelGlsl(model, key.math));
  const CompileResult r = compileEmbedded("ray/raytrace.comp", ShaderStage::Compute, options);
  if (!r.ok()) throw Error("model '" + model.name + "' does not compile for the ray tracer:\n" + r.errorText());
  SpecializationConstants constants;
  for (const auto& [id, bits] : scene.constants)
    constants.add(id, bits);
  constants.add(SL_SPEC_RAY_SHADOWS, key.shadows).add(SL_SPEC_RAY_OUTPUT, key.output);
  constants.add(SL_SPEC_RAY_FILTER, std::bit_cast<uint32_t>(key.filter))
    .add(SL_SPEC_RAY_PERSPECTIVE, key.perspective)
    .add(SL_SPEC_RAY_ONE_PASS, key.onePass)
    .add(SL_SPEC_RAY_HALF_IMAGE, key.halfImage);
  using T = vk::DescriptorType;
  return ComputeProgram(ctx, {.spirv = r.spirv,
                              .bindings = {{SL_BINDING_RAY_FRAME, T::eUniformBuffer},
                                           {SL_BINDING_RAY_DIRECT, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_DIRECT_IDS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_LIGHT_CELLS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_CAMERA_CELLS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_LIGHT_GRIDS, T::eUniformBuffer},
                                           {SL_BINDING_RAY_SPHERE_CELLS, T::eUniformTexelBuffer},
                                           {SL_BINDING_LIGHTS, T::eUniformBuffer},
                                           {SL_BINDING_INSTANCES, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_INSTANCE_UINTS, T::eUniformTexelBuffer},
                                           {SL_BINDING_BRDF_PARAMS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_NODES, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_PRIMITIVES, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_PRIMITIVE_IDS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_RECORDS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_RECORD_IDS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_VERTICES, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_TEXELS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_TEXTURES, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_INSTANCE_TEXTURES, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_ACCUM},
                                           {SL_BINDING_RAY_IMAGE},
                                           {SL_BINDING_RAY_STATS},
                                           {SL_BINDING_BRDF_LOOPS},
                                           {SL_BINDING_MEASURED}},
                              .pushConstantSize = sizeof(gpu::GpuRayPush),
                              .basePushOffset = offsetof(gpu::GpuRayPush, baseX),
                              .localSize = {SL_RAY_LOCAL_SIZE_X, SL_RAY_LOCAL_SIZE_Y, 1},
                              .constants = std::move(constants)});
}

ComputeProgram buildQueryProgram(const Context& ctx, const RayProgramScene& scene)
{
  const CompileResult r = compileEmbedded("ray/trace.comp", ShaderStage::Compute, rayCompileOptions(ctx, scene));
  if (!r.ok()) throw Error("ray/trace.comp does not compile:\n" + r.errorText());
  using T = vk::DescriptorType;
  return ComputeProgram(ctx, {.spirv = r.spirv,
                              .bindings = {{SL_BINDING_RAY_DIRECT, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_DIRECT_IDS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_NODES, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_PRIMITIVES, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_PRIMITIVE_IDS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_RECORDS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_RECORD_IDS, T::eUniformTexelBuffer},
                                           {SL_BINDING_RAY_QUERIES}},
                              .pushConstantSize = sizeof(gpu::GpuRayQueryPush),
                              .basePushOffset = offsetof(gpu::GpuRayQueryPush, base),
                              .localSize = {SL_RAY_QUERY_LOCAL_SIZE, 1, 1}});
}

std::string tooLarge(const Context& ctx, const char* what, uint64_t bytes, const char* limit, uint64_t limitBytes)
{
  return "the scene is too large for the ray tracer on " + ctx.deviceInfo().name + ": its " + what + " take " +
         std::to_string(bytes >> 20) + " MiB, more than the device's " + limit + " of " + std::to_string(limitBytes >> 20) +
         " MiB";
}

// A buffer holding `data`: the scene's own memory where the device shares the host's and imports
// it (no copy of the ray tracer's largest arrays: 570 MB for 4M triangles), else a copy. The
// imported buffer is whole blocks, which `limit` (what a descriptor of it reaches) must hold.
template <typename T, typename A>
Buffer sceneBuffer(const Context& ctx, const std::vector<T, A>& data, vk::BufferUsageFlags usage, uint64_t limit)
{
  if constexpr (std::is_same_v<A, HostAllocator<T>>)
    if (!data.empty() && unifiedMemory(ctx))
      if (auto b = importHostMemory(ctx, const_cast<T*>(data.data()), data.size() * sizeof(T), usage); b && b->size <= limit)
        return std::move(*b);
  return createBufferWith<T>(ctx, std::span<const T>(data), usage);
}

// A buffer of vec4-sized texels holding `data`, with the views of it that are asked for: RGBA32F
// into `floats`, RGBA32UI into `uints`.
template <typename T, typename A>
Buffer texelBuffer(const Context& ctx, const std::vector<T, A>& data, const char* what, vk::raii::BufferView* floats,
                   vk::raii::BufferView* uints = nullptr)
{
  static_assert(sizeof(T) % 16 == 0);
  const uint64_t bytes = uint64_t(data.size()) * sizeof(T), limit = uint64_t(ctx.limits().maxTexelBufferElements) * 16;
  if (bytes > limit) throw Error(tooLarge(ctx, what, bytes, "maxTexelBufferElements (16-byte texels)", limit));
  Buffer b = sceneBuffer(ctx, data, vk::BufferUsageFlagBits::eUniformTexelBuffer, UINT64_MAX);
  // The views cover the data (an imported buffer is whole blocks, an empty one 16 bytes).
  const vk::DeviceSize range = std::max<vk::DeviceSize>(bytes, 16);
  for (auto [view, format] :
       {std::pair{floats, vk::Format::eR32G32B32A32Sfloat}, std::pair{uints, vk::Format::eR32G32B32A32Uint}})
    if (view)
      *view = vk::raii::BufferView(ctx.device(),
                                   vk::BufferViewCreateInfo{.buffer = *b.buffer, .format = format, .offset = 0, .range = range});
  return b;
}

}  // namespace

struct RayTracer::Programs {
  RayProgramScene scene;
  std::map<ProgramKey, ComputeProgram> render;
  std::optional<ComputeProgram> query;
};

RayTracer::RayTracer(const Context& ctx, uint32_t directLimit, Instancing instancing)
    : ctx_(ctx),
      directLimit_(std::min<uint32_t>(directLimit, SL_RAY_DIRECT_MAX)),
      instancing_(instancing),
      loops_(ctx),
      measured_(ctx),
      programs_(std::make_unique<Programs>())
{
}

RayTracer::~RayTracer() = default;

void RayTracer::setScene(const Scene& scene, const BrdfModel& model, const std::vector<ParamValues>& perInstance)
{
  if (perInstance.size() != scene.instances.size())
    throw Error("RayTracer::setScene: " + std::to_string(perInstance.size()) + " parameter sets for " +
                std::to_string(scene.instances.size()) + " instances");
  std::vector<gpu::GpuLight> lights = gpuLights(scene);
  lightCount_ = uint32_t(lights.size());
  modelLoops_ = !brdfCompat(model).loopLines.empty();
  paramsPerSet_ = uint32_t(model.params.size());
  RayProgramScene features;
  std::vector<gpu::GpuInstance> instances;
  std::vector<glm::vec4> params;
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    instances.push_back(gpuInstance(scene, uint32_t(i)));
    features.refraction = features.refraction || instances.back().optics.x > 0.0f;
    features.textured = features.textured || glm::any(glm::notEqual(instances.back().textures, glm::uvec4(0u)));
    features.alphaMask = features.alphaMask || instances.back().indices.z == SL_ALPHA_MODE_MASK;
    if (perInstance[i].size() != paramsPerSet_)
      throw Error("RayTracer::setScene: instance " + std::to_string(i) + " has " + std::to_string(perInstance[i].size()) +
                  " parameters; model '" + model.name + "' has " + std::to_string(paramsPerSet_));
    params.insert(params.end(), perInstance[i].begin(), perInstance[i].end());
  }
  // The parameters' tags and shared values are constants, as on the raster path. Its lights are
  // not: each baked light inlines the model and a shadow ray's trace once more, and on lavapipe that
  // larger program took 30 ms more to build at every run and drew 15% slower (docs/raytrace.md).
  features.constants = sceneConstants(lights, 0, model, perInstance);
  lights.resize(SL_MAX_LIGHTS);  // the shaders declare the whole array
  uploadTextures(scene);
  // The buffers may be imported over the last RayScene's memory (sceneBuffer): they go first.
  for (vk::raii::BufferView* view : {&nodeView_, &primitiveView_, &primitiveIdView_, &vertexView_})
    *view = vk::raii::BufferView(nullptr);
  nodes_ = Buffer();
  primitives_ = Buffer();
  vertices_ = Buffer();
  scene_ = buildRayScene(scene, instancing_);
  nodes_ = texelBuffer(ctx_, scene_.nodes, "BVH nodes", &nodeView_);
  primitives_ = texelBuffer(ctx_, scene_.primitives, "primitives", &primitiveView_, &primitiveIdView_);
  vertices_ = texelBuffer(ctx_, scene_.vertices, "vertices", &vertexView_);
  features.instanced = scene_.instanced();
  features.worldRecord = std::any_of(scene_.records.begin(), scene_.records.end(),
                                     [](const gpu::GpuRayRecord& r) { return r.ids.y == SL_RAY_PER_PRIMITIVE; });
  records_ = texelBuffer(ctx_, scene_.records, "instance records", &recordView_, &recordIdView_);
  features.spheres = scene_.spheres > 0;
  features.triangles = scene_.triangles > 0;
  features.flatTriangles = flatTriangles(scene_);
  directPrimitives_ = directPrimitives(scene_, directLimit_, features);
  direct_ =
    texelBuffer(ctx_, std::vector<gpu::GpuRayDirect>{directPrimitives_}, "direct primitives", &directView_, &directIdView_);
  const DirectScene direct = directScene(directPrimitives_, features);
  // A directly traced scene's shadow rays test only their light buffer cell's candidates.
  LightCells cells{.texels = {glm::uvec4(0u)}, .axes = std::vector<glm::vec4>(2 * SL_MAX_LIGHTS), .resolution = 1};
  if (features.direct) cells = lightCells(direct, std::span(lights).first(lightCount_));
  lightCells_ = texelBuffer(ctx_, cells.texels, "light buffers", nullptr, &lightCellView_);
  lightGrids_ = createBufferWith<glm::vec4>(ctx_, cells.axes, vk::BufferUsageFlagBits::eUniformBuffer);
  lightCellSide_ = cells.resolution;
  // The kinds of primitive a shadow ray can meet there: the shader leaves out the other's loop.
  uint32_t shadowKinds = features.direct ? 0u : SL_RAY_SHADOW_SPHERES | SL_RAY_SHADOW_TRIANGLES;
  for (const glm::uvec4& c : cells.texels)
    shadowKinds |= ((c.x | c.y) != 0u ? SL_RAY_SHADOW_SPHERES : 0u) | ((c.z | c.w) != 0u ? SL_RAY_SHADOW_TRIANGLES : 0u);
  features.constants.emplace_back(SL_SPEC_RAY_SHADOW_KINDS, shadowKinds);
  // And its mirror rays off a sphere, their cell's of the sphere's cube of directions.
  sphereCells_ = texelBuffer(ctx_, features.direct ? sphereCells(direct) : std::vector{glm::uvec4(0u)}, "sphere cells", nullptr,
                             &sphereCellView_);
  mirrorNormals_ = planeMirrorNormals(direct, scene_, instances);
  instances_ = texelBuffer(ctx_, instances, "instances", &instanceView_, &instanceUintView_);
  params_ = texelBuffer(ctx_, params, "parameter sets", &paramView_);
  lights_ = createBufferWith<gpu::GpuLight>(ctx_, lights, vk::BufferUsageFlagBits::eUniformBuffer);
  measured_.set(model);
  // The programs bake the model and the light count.
  model_ = model;
  programs_->render.clear();
  programs_->query.reset();
  programs_->scene = std::move(features);
}

void RayTracer::uploadTextures(const Scene& scene)
{
  // Every texture's RGBA8 texels in one buffer (a texture whose texels do not match its size is
  // one white texel, as on the raster path), then a white texel for the slots without one.
  std::vector<uint8_t> texels;
  std::vector<gpu::GpuRayTexture> table;
  auto add = [&](const Texture& t) {
    const bool whole = t.width > 0 && t.height > 0 && t.rgba8.size() == size_t(t.width) * t.height * 4;
    const uint32_t wrap =
      uint32_t(t.wrapS) | uint32_t(t.wrapT) << 2 | (t.magFilter == Texture::Filter::Linear ? SL_RAY_TEXTURE_LINEAR : 0u);
    table.push_back({glm::uvec4(uint32_t(texels.size() / 4), whole ? t.width : 1, whole ? t.height : 1, wrap)});
    if (whole)
      texels.insert(texels.end(), t.rgba8.begin(), t.rgba8.end());
    else
      texels.insert(texels.end(), {255, 255, 255, 255});
  };
  for (const Texture& t : scene.textures)
    add(t);
  add(Texture{.width = 1, .height = 1, .rgba8 = {255, 255, 255, 255}, .magFilter = Texture::Filter::Nearest});
  std::vector<glm::uvec4> slots;
  for (const Instance& inst : scene.instances) {
    const std::array<uint32_t, 4> s = textureSlots(scene, inst);
    slots.emplace_back(s[0], s[1], s[2], s[3]);
  }
  const uint64_t limit = ctx_.limits().maxTexelBufferElements;
  if (texels.size() / 4 > limit)
    throw Error("the scene's textures are too large for the ray tracer on " + ctx_.deviceInfo().name + ": " +
                std::to_string(texels.size() / 4) + " texels, more than the device's maxTexelBufferElements of " +
                std::to_string(limit));
  texels_ = createBufferWith<uint8_t>(ctx_, texels, vk::BufferUsageFlagBits::eUniformTexelBuffer);
  texelView_ = vk::raii::BufferView(
    ctx_.device(),
    vk::BufferViewCreateInfo{.buffer = *texels_.buffer, .format = vk::Format::eR8G8B8A8Unorm, .range = texels.size()});
  textures_ = texelBuffer(ctx_, table, "texture table", nullptr, &textureView_);
  instanceTextures_ = texelBuffer(ctx_, slots, "instance textures", nullptr, &instanceTextureView_);
}

bool RayTracer::tracesDirectly() const { return programs_->scene.direct; }

RenderedImage RayTracer::render(const Camera& camera, const RayRenderOptions& o)
{
  if (!model_) throw Error("RayTracer::render before setScene");
  if (o.width == 0 || o.height == 0) throw UsageError("the image size must be positive");
  checkSampling(o.samplesPerPixel, o.filter);
  if (o.maxDepth < 1 || o.maxDepth > kMaxRayDepth)
    throw UsageError("--max-depth " + std::to_string(o.maxDepth) + ": expected 1 to " + std::to_string(kMaxRayDepth));
  const uint32_t output = o.output == Output::Uv       ? SL_RAY_OUTPUT_UV
                          : o.output == Output::Normal ? SL_RAY_OUTPUT_NORMAL
                                                       : SL_RAY_OUTPUT_RADIANCE;
  const RayProgramScene& features = programs_->scene;
  const uint32_t perTrace = features.direct ? features.directSpheres + features.directTriangles : 8 * scene_.depth;
  const uint32_t perDispatch = samplesPerDispatch(o.maxDepth, lightCount_, perTrace, modelLoops_);
  const CameraMatrices cam = cameraMatrices(camera, float(o.width) / float(o.height));
  const ProgramKey key{.math = o.nativeMath ? ModelMath::Native : ModelMath::Precise,
                       .aovs = o.aovs != 0,
                       .shadows = o.shadows,
                       .output = output,
                       .filter = o.samplesPerPixel == 1 ? SL_RAY_CENTRE_ONLY : int32_t(filterParameters(o.filter).x),
                       .perspective = cam.perspective,
                       .onePass = o.samplesPerPixel <= perDispatch,
                       .halfImage = o.halfImage};
  if (o.halfImage && o.aovs != 0) throw Error("RayTracer::render: a half image has no AOVs");
  const bool aovs = key.aovs;
  auto found = programs_->render.find(key);
  if (found == programs_->render.end())
    found = programs_->render.emplace(key, buildRenderProgram(ctx_, *model_, key, programs_->scene)).first;
  ComputeProgram& program = found->second;

  // The pixels rendered: the region's, in tiles from its corner (a pixel's value does not depend
  // on its tile).
  const PixelRegion region = o.region.value_or(PixelRegion{0, 0, o.width, o.height});
  if (region.x1 > o.width || region.y1 > o.height || region.x0 >= region.x1 || region.y0 >= region.y1)
    throw Error("RayTracer::render: the region is empty or outside the image");
  const glm::dmat4 clipToCamera = glm::inverse(glm::dmat4(cam.projection));
  gpu::GpuRayFrame frame{.clipToCamera = glm::mat4(clipToCamera),
                         .cameraToWorld = camera.cameraToWorld,
                         .eye = glm::vec4(cam.position, cam.perspective ? 1.0f : 0.0f),
                         .forward = glm::vec4(cam.forward, 0.0f),
                         .image = glm::uvec4(o.width, o.height, o.samplesPerPixel, o.maxDepth),
                         .pixelFilter = filterParameters(o.filter),
                         .options = glm::uvec4(0u, paramsPerSet_, o.seed, 0u)};
  // A directly traced scene's camera rays test only their pixel block's candidates.
  CameraCells blocks{.texels = {glm::uvec4(0u), glm::uvec4(0u)}};
  if (features.direct) blocks = cameraCells(directScene(directPrimitives_, features), frame, region, mirrorNormals_);
  frame.cull = glm::uvec4(blocks.firstX, blocks.firstY, blocks.countX, lightCellSide_);
  frame.mirrors = glm::uvec4(planeMirrorBits(mirrorNormals_), 0u, 0u);
  vk::raii::BufferView blockView{nullptr};
  const Buffer blockCells = texelBuffer(ctx_, blocks.texels, "camera blocks", nullptr, &blockView);
  using U = vk::BufferUsageFlagBits;
  const Buffer frameBuffer = createBufferWith<gpu::GpuRayFrame>(ctx_, std::span(&frame, 1), U::eUniformBuffer);
  const uint32_t outW = region.width(), outH = region.height();
  // Per pixel: the sums (and the AOVs' sums), and the filtered pixel (and its AOVs), ray_layout.h.
  const uint32_t accumVec4s = aovs ? SL_RAY_ACCUM_VEC4S_AOVS : 2, imageVec4s = aovs ? SL_RAY_IMAGE_VEC4S_AOVS : 1;
  const glm::uvec2 tileSide = tileSize(
    outW, outH, o.samplesPerPixel, ctx_.limits().maxStorageBufferRange / (std::max(accumVec4s, imageVec4s) * sizeof(glm::vec4)));
  const uint32_t tileW = tileSide.x, tileH = tileSide.y;
  const vk::DeviceSize tilePixels = vk::DeviceSize(tileW) * tileH;
  // A tile of one dispatch keeps its sums in registers: its buffer is a placeholder.
  const Buffer accum =
    createBuffer(ctx_, (key.onePass ? 1 : tilePixels) * accumVec4s * sizeof(glm::vec4), U::eStorageBuffer, MemoryUse::Device);
  Buffer stats = createBuffer(ctx_, sizeof(gpu::GpuRayStats), U::eStorageBuffer, MemoryUse::Upload);
  std::memset(stats.mapped, 0, sizeof(gpu::GpuRayStats));
  program.bind(SL_BINDING_RAY_FRAME, frameBuffer);
  program.bind(SL_BINDING_RAY_DIRECT, directView_);
  program.bind(SL_BINDING_RAY_DIRECT_IDS, directIdView_);
  program.bind(SL_BINDING_RAY_LIGHT_CELLS, lightCellView_);
  program.bind(SL_BINDING_RAY_CAMERA_CELLS, blockView);
  program.bind(SL_BINDING_RAY_LIGHT_GRIDS, lightGrids_);
  program.bind(SL_BINDING_RAY_SPHERE_CELLS, sphereCellView_);
  program.bind(SL_BINDING_LIGHTS, lights_);
  program.bind(SL_BINDING_INSTANCES, instanceView_);
  program.bind(SL_BINDING_RAY_INSTANCE_UINTS, instanceUintView_);
  program.bind(SL_BINDING_BRDF_PARAMS, paramView_);
  program.bind(SL_BINDING_RAY_NODES, nodeView_);
  program.bind(SL_BINDING_RAY_PRIMITIVES, primitiveView_);
  program.bind(SL_BINDING_RAY_PRIMITIVE_IDS, primitiveIdView_);
  program.bind(SL_BINDING_RAY_RECORDS, recordView_);
  program.bind(SL_BINDING_RAY_RECORD_IDS, recordIdView_);
  program.bind(SL_BINDING_RAY_VERTICES, vertexView_);
  program.bind(SL_BINDING_RAY_TEXELS, texelView_);
  program.bind(SL_BINDING_RAY_TEXTURES, textureView_);
  program.bind(SL_BINDING_RAY_INSTANCE_TEXTURES, instanceTextureView_);
  program.bind(SL_BINDING_RAY_ACCUM, accum);
  program.bind(SL_BINDING_RAY_STATS, stats);
  program.bind(SL_BINDING_BRDF_LOOPS, loops_.buffer());
  program.bind(SL_BINDING_MEASURED, measured_.buffer());
  loops_.clear();

  RenderedImage image;
  image.width = outW;
  image.height = outH;
  const size_t pixels = size_t(outW) * outH;
  // The radiance: vec4s, or half bits; the image buffer's pixels hold it first, then the AOVs.
  if (key.halfImage)
    image.rgbaHalf.resize(pixels * 4);
  else
    image.rgba.resize(pixels * 4);
  char* radiance = key.halfImage ? reinterpret_cast<char*>(image.rgbaHalf.data()) : reinterpret_cast<char*>(image.rgba.data());
  const size_t radianceBytes = key.halfImage ? 4 * sizeof(uint16_t) : sizeof(glm::vec4);
  const size_t pixelBytes = key.halfImage ? radianceBytes : imageVec4s * sizeof(glm::vec4);
  // The last dispatch of each tile writes its pixels into the image itself where the device imports
  // host memory: no copy, and the pages are first touched by the device's threads, not the host's
  // one. With AOVs, or without the import, into the tile's own buffer, copied out after each tile.
  std::optional<Buffer> intoImage;
  if (!aovs)
    if (auto b = importHostMemory(ctx_, radiance, pixels * radianceBytes, U::eStorageBuffer);
        b && b->size <= ctx_.limits().maxStorageBufferRange)
      intoImage = std::move(*b);
  const Buffer tile = intoImage ? Buffer() : createBuffer(ctx_, tilePixels * pixelBytes, U::eStorageBuffer, MemoryUse::Readback);
  program.bind(SL_BINDING_RAY_IMAGE, intoImage ? *intoImage : tile);
  AovImage& aov = image.aovs;
  if (aovs) {
    aov.width = outW;
    aov.height = outH;
    aov.positionDepth.resize(pixels);
    aov.normalU.resize(pixels);
    aov.albedoV.resize(pixels);
    aov.ids.resize(pixels);
    if (has(o.aovs, Aov::NonFinite)) aov.nonFinite.resize(pixels);
  }
  const uint32_t tilesX = (outW + tileW - 1) / tileW, tilesY = (outH + tileH - 1) / tileH;
  ctx_.setActivity("ray tracing with model " + model_->name);
  for (uint32_t ty = 0; ty < tilesY; ++ty) {
    for (uint32_t tx = 0; tx < tilesX; ++tx) {
      // (x0, y0): the tile's corner in the output; the shader takes it in the whole image.
      const uint32_t x0 = tx * tileW, y0 = ty * tileH;
      const uint32_t w = std::min(tileW, outW - x0), h = std::min(tileH, outH - y0);
      ctx_.submitAndWait([&](vk::CommandBuffer cmd) {
        for (uint32_t s = 0; s < o.samplesPerPixel; s += perDispatch) {
          if (s > 0) shaderWritesToShader(cmd);
          const uint32_t n = std::min(perDispatch, o.samplesPerPixel - s);
          program.dispatch(cmd, glm::uvec2(w, h),
                           gpu::GpuRayPush{.tileX = region.x0 + x0,
                                           .tileY = region.y0 + y0,
                                           .tileWidth = w,
                                           .tileHeight = h,
                                           .firstSample = s,
                                           .sampleCount = n,
                                           .last = s + n == o.samplesPerPixel ? 1u : 0u,
                                           .imageFirst = intoImage ? y0 * outW + x0 : 0u,
                                           .imageStride = intoImage ? outW : w});
        }
        shaderWritesToHost(cmd);
      });
      loops_.check(*model_, {"pixel", "pixels"});
      if (o.progress) o.progress(double(ty * tilesX + tx + 1) / double(tilesX * tilesY));
      if (intoImage) continue;
      invalidateForHost(ctx_, tile);
      const auto* src = static_cast<const glm::vec4*>(tile.mapped);
      for (uint32_t y = 0; y < h; ++y) {
        if (!aovs) {
          std::memcpy(radiance + (size_t(y0 + y) * outW + x0) * radianceBytes,
                      static_cast<const char*>(tile.mapped) + size_t(y) * w * radianceBytes, size_t(w) * radianceBytes);
          continue;
        }
        for (uint32_t x = 0; x < w; ++x) {
          const glm::vec4* p = src + (size_t(y) * w + x) * imageVec4s;
          const size_t i = size_t(y0 + y) * outW + x0 + x;
          std::memcpy(image.rgba.data() + i * 4, p, sizeof(glm::vec4));
          aov.positionDepth[i] = p[1];
          aov.normalU[i] = p[2];
          aov.albedoV[i] = p[3];
          aov.ids[i] = glm::uvec2(std::bit_cast<uint32_t>(p[4].x), std::bit_cast<uint32_t>(p[4].y));
          if (!aov.nonFinite.empty()) aov.nonFinite[i] = p[4].z;
        }
      }
    }
  }
  image.nonFiniteCount = static_cast<const gpu::GpuRayStats*>(stats.mapped)->nonFinitePixels;
  return image;
}

std::vector<RayHit> RayTracer::trace(std::span<const Ray> rays, bool anyHit)
{
  if (rays.empty()) return {};
  if (!programs_->query) programs_->query.emplace(buildQueryProgram(ctx_, programs_->scene));
  ComputeProgram& program = *programs_->query;
  std::vector<gpu::GpuRayQuery> queries(rays.size());
  for (size_t i = 0; i < rays.size(); ++i)
    queries[i] = {glm::vec4(rays[i].origin, rays[i].tMin), glm::vec4(rays[i].direction, rays[i].tMax), glm::vec4(0.0f),
                  glm::uvec4(0u)};
  const vk::DeviceSize bytes = queries.size() * sizeof(gpu::GpuRayQuery);
  if (bytes > ctx_.limits().maxStorageBufferRange) throw Error("RayTracer::trace: too many rays for one call");
  // Written by the host and then by the device: coherent upload memory needs no flush either way.
  Buffer buffer = createBuffer(ctx_, bytes, vk::BufferUsageFlagBits::eStorageBuffer, MemoryUse::Upload);
  std::memcpy(buffer.mapped, queries.data(), bytes);
  program.bind(SL_BINDING_RAY_DIRECT, directView_);
  program.bind(SL_BINDING_RAY_DIRECT_IDS, directIdView_);
  program.bind(SL_BINDING_RAY_NODES, nodeView_);
  program.bind(SL_BINDING_RAY_PRIMITIVES, primitiveView_);
  program.bind(SL_BINDING_RAY_PRIMITIVE_IDS, primitiveIdView_);
  program.bind(SL_BINDING_RAY_RECORDS, recordView_);
  program.bind(SL_BINDING_RAY_RECORD_IDS, recordIdView_);
  program.bind(SL_BINDING_RAY_QUERIES, buffer);
  program.run(uint32_t(rays.size()), gpu::GpuRayQueryPush{.count = uint32_t(rays.size()), .anyHit = anyHit ? 1u : 0u});
  std::memcpy(queries.data(), buffer.mapped, bytes);
  std::vector<RayHit> hits(rays.size());
  for (size_t i = 0; i < rays.size(); ++i)
    hits[i] = {queries[i].hit.x >= 0.0f, queries[i].hit.x, glm::vec2(queries[i].hit.y, queries[i].hit.z), queries[i].ids.y};
  return hits;
}

}  // namespace shadelab
