#include "bench/runner.h"

#include <chrono>
#include <ctime>
#include <map>

#include "bench/bench_scene.h"
#include "bench/host_info.h"
#include "error.h"
#include "render/raster.h"
#include "render/ray_tracer.h"
#include "scene/builtin.h"
#include "scene/gltf.h"
#include "shadelab/version.h"

namespace shadelab {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string utcNow()
{
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

vk::Format colorFormatOf(const std::string& name)
{
  if (name == "rgba16f") return vk::Format::eR16G16B16A16Sfloat;
  if (name == "rgba32f") return vk::Format::eR32G32B32A32Sfloat;
  throw UsageError("bench colour format " + name + ": expected rgba16f or rgba32f");
}

Scene benchScene(const BenchSettings& s, Camera& camera)
{
  Scene scene;
  if (s.scene == "default") {
    scene = makeDefaultScene({.tessellation = s.tessellation});
  } else {
    scene = loadGltf(s.scene);
    if (scene.lights.empty()) scene.lights = defaultLightRig(scene.worldBounds());
  }
  camera =
    scene.cameras.empty() ? defaultCameraFor(scene.worldBounds(), float(s.width) / float(s.height)) : scene.cameras.front();
  if (s.lights > 0) ringLights(scene, s.lights);
  return scene;
}

BenchDevice benchDevice(const Context& ctx)
{
  const DeviceInfo& i = ctx.deviceInfo();
  return {.name = i.name,
          .type = i.typeString(),
          .driverName = i.driverName,
          .driverInfo = i.driverInfo,
          .driverVersion = i.driverVersionString(),
          .apiVersion = i.apiVersionString(),
          .uuid = i.uuid,
          .vendorId = i.vendorId,
          .deviceId = i.deviceId,
          .timestampPeriodNs = ctx.timestampPeriod()};
}

// Times one prepared case: the first frame, the warm-up, then the timed frames.
void timeFrames(const std::function<FrameTiming()>& frame, const BenchSettings& s, BenchCaseResult& result)
{
  result.firstDrawMilliseconds = frame().cpuMilliseconds;
  for (uint32_t i = 0; i < s.warmupFrames; ++i)
    frame();
  std::vector<double> cpu, gpu;
  bool allGpu = true;
  const auto start = Clock::now();
  const size_t wanted = s.durationSeconds > 0.0 ? 0 : std::max<uint32_t>(s.frames, 1);
  cpu.reserve(wanted);
  gpu.reserve(wanted);
  while (wanted ? cpu.size() < wanted : (cpu.size() < 3 || secondsSince(start) < s.durationSeconds)) {
    const FrameTiming t = frame();
    cpu.push_back(t.cpuMilliseconds);
    if (t.gpuMilliseconds)
      gpu.push_back(*t.gpuMilliseconds);
    else
      allGpu = false;
  }
  result.cpuMilliseconds = summarize(std::move(cpu));
  if (allGpu) result.gpuMilliseconds = summarize(std::move(gpu));
}

}  // namespace

std::vector<BenchCase> benchCases(const BenchSettings& s)
{
  std::vector<BenchCase> cases;
  if (s.renderer == "ray") {
    cases.push_back({"null", "ray", "-", s.width, s.height, true});
    for (const std::string& brdf : s.brdfs)
      cases.push_back({brdf, "ray", "-", s.width, s.height, false});
    return cases;
  }
  for (const std::string& interpolation : s.interpolations) {
    cases.push_back({"null", "phong", interpolation, s.width, s.height, true});
    for (const std::string& brdf : s.brdfs)
      for (const std::string& shading : s.shadings)
        cases.push_back({brdf, shading, interpolation, s.width, s.height, false});
  }
  return cases;
}

BenchReport runBench(Context& ctx, const BenchSettings& settings, const BenchProgressFn& progress)
{
  const auto start = Clock::now();
  BenchReport report;
  report.startedAt = utcNow();
  report.shadelabVersion = SHADELAB_VERSION;
  report.gitHash = SHADELAB_GIT_HASH;
  report.device = benchDevice(ctx);
  report.host = hostInfo();
  report.settings = settings;
  // The ray tracer's frames are whole renders timed on the host.
  report.timeSource = ctx.timestampPeriod() && settings.renderer != "ray" ? "gpu" : "cpu";
  const uint32_t validationBefore = ctx.validationLog().count;

  const uint32_t maxDim = ctx.limits().maxImageDimension2D;
  if (settings.width < 1 || settings.height < 1 || settings.width > maxDim || settings.height > maxDim)
    throw UsageError("-W/-H: " + std::to_string(settings.width) + "x" + std::to_string(settings.height) + " is outside 1.." +
                     std::to_string(maxDim) + " on " + ctx.deviceInfo().name);
  const vk::Format format = colorFormatOf(settings.colorFormat);
  if (settings.math != "precise" && settings.math != "native")
    throw UsageError("bench math " + settings.math + ": expected precise or native");
  const bool nativeMath = settings.math == "native";
  std::map<std::string, BrdfModel> models;  // resolved before any work, so a bad name fails at once
  for (const std::string& name : settings.brdfs)
    models.emplace(name, resolveModel(name));
  const bool ray = settings.renderer == "ray";
  if (!ray && settings.renderer != "raster") throw UsageError("--renderer " + settings.renderer + ": expected raster or ray");
  const std::optional<PixelFilter> filter = parsePixelFilter(settings.filter);
  if (!filter) throw UsageError("--filter " + settings.filter + ": expected box, tent, gaussian or mitchell");
  for (const std::string& s : settings.shadings)
    if (!parseShading(s)) throw UsageError("--shading " + s + ": expected flat, gouraud or phong");
  for (const std::string& i : settings.interpolations)
    if (!parseInterpolation(i)) throw UsageError("--interpolation " + i + ": expected perspective or affine");

  Camera camera;
  const Scene scene = benchScene(settings, camera);
  report.lightCount = uint32_t(scene.lights.size());

  RasterRenderer renderer(ctx);
  RayTracer tracer(ctx);
  const std::vector<BenchCase> cases = benchCases(settings);
  std::string modelOnDevice;
  std::map<std::string, double> nullMilliseconds;  // by interpolation
  for (size_t k = 0; k < cases.size(); ++k) {
    const BenchCase& c = cases[k];
    if (progress) progress({k, cases.size(), c.key(), secondsSince(start)});
    // The scene is uploaded once per model; the renderer keeps that model's pipelines meanwhile.
    if (c.brdf != modelOnDevice) {
      const BrdfModel& model = c.isNull ? nullModel() : models.at(c.brdf);
      if (ray) {
        tracer.setScene(scene, model, instanceParams(scene, model));
        report.triangles = tracer.rayScene().triangles;
      } else {
        renderer.setScene(scene, model, instanceParams(scene, model));
        report.triangles = renderer.gpuScene().triangleCount;
      }
      modelOnDevice = c.brdf;
    }
    BenchCaseResult result;
    result.benchCase = c;
    if (ray) {
      // A frame is a whole render: the tiles' dispatches and the readback (docs/bench.md). The null
      // case writes the camera rays' uv: traversal without shading.
      const RayRenderOptions options{.width = c.width,
                                     .height = c.height,
                                     .samplesPerPixel = settings.spp,
                                     .filter = *filter,
                                     .maxDepth = settings.maxDepth,
                                     .output = c.isNull ? Output::Uv : Output::Radiance,
                                     .nativeMath = nativeMath};
      const auto built = Clock::now();
      tracer.render(camera, RayRenderOptions{.width = 1, .height = 1, .output = options.output, .nativeMath = nativeMath});
      result.pipelineSeconds = secondsSince(built);
      timeFrames(
        [&] {
          const auto t = Clock::now();
          tracer.render(camera, options);
          return FrameTiming{.cpuMilliseconds = secondsSince(t) * 1e3};
        },
        settings, result);
    } else {
      const Variant variant{*parseShading(c.shading), *parseInterpolation(c.interpolation),
                            c.isNull ? Output::Uv : Output::Radiance, nativeMath};
      const RenderOptions options{.width = c.width,
                                  .height = c.height,
                                  .shading = variant.shading,
                                  .interpolation = variant.interpolation,
                                  .output = variant.output,
                                  .colorFormat = format,
                                  .nativeMath = nativeMath,
                                  .samplesPerPixel = settings.spp,
                                  .filter = *filter};
      result.pipelineSeconds = renderer.preparePipeline(camera, options);
      renderer.prepareFrameLoop(camera, options);
      timeFrames([&] { return renderer.submitFrame(); }, settings, result);
    }
    const double ms = result.frameMilliseconds();
    if (ms > 0.0) {
      result.mpixelsPerSecond = double(c.width) * c.height / (ms * 1e3);
      result.mtrianglesPerSecond = double(report.triangles) / (ms * 1e3);
    }
    if (c.isNull) nullMilliseconds[c.interpolation] = ms;
    const double floor = nullMilliseconds[c.interpolation];
    result.ratioToNull = floor > 0.0 ? ms / floor : 0.0;
    report.cases.push_back(std::move(result));
  }
  report.score = benchScore(report.cases);
  report.validationMessages = ctx.validationLog().count - validationBefore;
  report.elapsedSeconds = secondsSince(start);
  return report;
}

}  // namespace shadelab
