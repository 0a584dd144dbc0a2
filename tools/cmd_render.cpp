#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <future>
#include <optional>

#include <sys/resource.h>
#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>

#include "brdf/model.h"
#include "commands.h"
#include "error.h"
#include "frame_sequence.h"
#include "image/atomic_file.h"
#include "image/exr.h"
#include "image/png.h"
#include "options.h"
#include "render/raster.h"
#include "render/ray_tracer.h"
#include "scene/builtin.h"
#include "scene/gltf.h"
#include "shadelab/version.h"
#include "vk/context.h"

namespace shadelab {
namespace {

struct RenderArgs {
  std::string scene;
  std::string output;
  std::string png;
  int64_t width = 1920, height = 1080;
  std::string device;
  bool validate = false;
  bool verbose = false;
  std::string brdf;
  std::vector<std::string> params;
  std::string shading = "phong";
  std::string interpolation = "perspective";
  int64_t tessellation = 32;
  std::string exrType = "half";
  std::string math = "precise";
  std::string exrCompression = "zip";
  double timeout = 120.0;
  float exposure = 0.0f;
  std::string tonemap = "clamp";
  std::string aov;
  std::string show = "radiance";
  bool compare = false;
  std::string sweep;
  std::string camera;
  std::optional<int> sceneIndex;
  std::string renderer = "raster";
  int64_t maxDepth = 4;
  int64_t spp = 1;
  std::string filter = "gaussian";
  bool noShadows = false;
  std::string instancing = "auto";
  std::string tile, region;  // --tile K/N, --region X0,Y0,X1,Y1
  std::string frames;        // --frames A:B
  std::optional<int64_t> frame;
  double orbit = 0.0;
};

// --tile K/N: the K-th of N bands of rows; --region X0,Y0,X1,Y1: a box, half-open. UsageError
// naming the option for anything else.
std::optional<PixelRegion> parseRegion(const RenderArgs& a)
{
  auto numbers = [](const std::string& text, char separator, size_t count) {
    std::vector<int64_t> v;
    size_t start = 0;
    for (size_t i = 0; i < count; ++i) {
      const size_t end = i + 1 < count ? text.find(separator, start) : text.size();
      const std::string part = end == std::string::npos ? "" : text.substr(start, end - start);
      if (part.empty() || part.size() > 9 || !std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; }))
        return std::vector<int64_t>{};
      v.push_back(std::stoll(part));
      start = end + 1;
    }
    return v;
  };
  if (!a.tile.empty() && !a.region.empty()) throw UsageError("--tile and --region each choose the pixels: give one");
  if (!a.tile.empty()) {
    const auto v = numbers(a.tile, '/', 2);
    if (v.size() != 2 || v[1] < 1 || v[0] < 1 || v[0] > v[1])
      throw UsageError("--tile " + a.tile + ": expected K/N with 1 <= K <= N (the K-th of N bands of rows)");
    if (v[1] > a.height)
      throw UsageError("--tile " + a.tile + ": " + std::to_string(v[1]) + " bands of a " + std::to_string(a.height) +
                       "-row image; at most one band per row");
    return PixelRegion{0, uint32_t((v[0] - 1) * a.height / v[1]), uint32_t(a.width), uint32_t(v[0] * a.height / v[1])};
  }
  if (!a.region.empty()) {
    const auto v = numbers(a.region, ',', 4);
    if (v.size() != 4 || v[0] >= v[2] || v[1] >= v[3] || v[2] > a.width || v[3] > a.height)
      throw UsageError("--region " + a.region + ": expected X0,Y0,X1,Y1 with 0 <= X0 < X1 <= " + std::to_string(a.width) +
                       " and 0 <= Y0 < Y1 <= " + std::to_string(a.height) + " (pixels, X1 and Y1 excluded)");
    return PixelRegion{uint32_t(v[0]), uint32_t(v[1]), uint32_t(v[2]), uint32_t(v[3])};
  }
  return std::nullopt;
}

// --orbit: the camera turned about the vertical (y) axis through the scene's centre.
Camera orbited(Camera camera, const glm::vec3& centre, double degrees)
{
  const glm::mat4 turn = glm::translate(glm::mat4(1.0f), centre) *
                         glm::rotate(glm::mat4(1.0f), float(glm::radians(degrees)), glm::vec3(0.0f, 1.0f, 0.0f)) *
                         glm::translate(glm::mat4(1.0f), -centre);
  camera.cameraToWorld = turn * camera.cameraToWorld;
  return camera;
}

// --camera: an index into the file's cameras or a camera's name; without it the first camera, and
// for a file without cameras one that frames the scene's bounds.
Camera chooseCamera(const Scene& scene, const std::string& selector, float aspect)
{
  if (selector.empty()) return scene.cameras.empty() ? defaultCameraFor(scene.worldBounds(), aspect) : scene.cameras[0];
  if (std::all_of(selector.begin(), selector.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const unsigned long i = std::stoul(selector);
    if (i < scene.cameras.size()) return scene.cameras[i];
  }
  for (const Camera& c : scene.cameras)
    if (c.name == selector) return c;
  std::string known;
  for (size_t i = 0; i < scene.cameras.size(); ++i)
    known +=
      (known.empty() ? "" : ", ") + std::to_string(i) + (scene.cameras[i].name.empty() ? "" : " (" + scene.cameras[i].name + ")");
  throw UsageError("--camera " + selector + ": " + scene.name + " has no such camera" +
                   (known.empty() ? std::string(" (it has none)") : "; its cameras: " + known));
}

// --compare: panels side by side (raster: flat | gouraud | phong; ray: raster phong | ray), and
// each panel's signed difference from the reference panel (phong; raster phong) in the layer
// "difference" (the reference's panel there is zero).
struct Comparison {
  uint32_t width = 0, height = 0;
  std::vector<float> sideBySide, difference;
};

Comparison compose(const std::vector<RenderedImage>& panels, size_t reference)
{
  Comparison c;
  const uint32_t w = panels[0].width, h = panels[0].height;
  const uint32_t n = uint32_t(panels.size());
  c.width = n * w;
  c.height = h;
  c.sideBySide.assign(size_t(c.width) * h * 4, 0.0f);
  c.difference.assign(size_t(c.width) * h * 4, 0.0f);
  for (uint32_t p = 0; p < n; ++p) {
    for (uint32_t y = 0; y < h; ++y) {
      for (uint32_t x = 0; x < w; ++x) {
        const size_t src = (size_t(y) * w + x) * 4, dst = (size_t(y) * c.width + p * w + x) * 4;
        for (int k = 0; k < 4; ++k) {
          c.sideBySide[dst + size_t(k)] = panels[p].rgba[src + size_t(k)];
          c.difference[dst + size_t(k)] =
            k == 3 ? 1.0f : panels[p].rgba[src + size_t(k)] - panels[reference].rgba[src + size_t(k)];
        }
      }
    }
  }
  return c;
}

// --sweep NAME=A:B: the parameter runs from A (left column) to B (right column) of the sphere grid;
// with --frames, from A (the first frame) to B (the last) in every instance, at `frameT` in [0, 1].
void applySweep(const BrdfModel& model, const Scene& scene, const std::string& sweep, std::vector<ParamValues>& params,
                std::optional<float> frameT = std::nullopt)
{
  const auto eq = sweep.find('='), colon = sweep.find(':');
  if (eq == std::string::npos || colon == std::string::npos || colon < eq)
    throw UsageError("--sweep " + sweep + ": expected NAME=FROM:TO");
  const std::string name = sweep.substr(0, eq);
  const std::string from = sweep.substr(eq + 1, colon - eq - 1), to = sweep.substr(colon + 1);
  ParamValues a = defaultValues(model), b = a;
  try {
    setParam(model, a, name, from);
    setParam(model, b, name, to);
  } catch (const UsageError& e) {
    // setParam speaks of --param NAME=VALUE; the user wrote --sweep.
    const std::string what = e.what();
    const size_t cut = what.find(": ");
    throw UsageError("--sweep " + sweep + ": " + (cut == std::string::npos ? what : what.substr(cut + 2)));
  }
  const size_t slot = size_t(model.find(name));
  if (frameT) {
    for (ParamValues& p : params)
      p[slot] = glm::mix(a[slot], b[slot], *frameT);
    return;
  }
  for (size_t i = 0; i < scene.instances.size() && i < 25; ++i) {
    const float t = float(i % 5) / 4.0f;  // column
    params[i][slot] = glm::mix(a[slot], b[slot], t);
  }
}

// A valid scene can still come out empty: too small or too far for the camera, or cut away by the
// near plane. Coverage is the alpha channel (1 where a surface was drawn).
void warnIfDegenerate(const ExrLayer& l, bool radiance, const std::string& sceneName)
{
  size_t covered = 0, lit = 0;
  const size_t n = size_t(l.width) * l.height;
  for (size_t i = 0; i < n; ++i) {
    bool a = false, rgb = false;
    if (l.rgbaHalf) {
      a = (l.rgbaHalf[i * 4 + 3] & 0x7fff) != 0;
      rgb = ((l.rgbaHalf[i * 4] | l.rgbaHalf[i * 4 + 1] | l.rgbaHalf[i * 4 + 2]) & 0x7fff) != 0;
    } else {
      a = l.rgba[i * 4 + 3] != 0.0f;
      rgb = l.rgba[i * 4] != 0.0f || l.rgba[i * 4 + 1] != 0.0f || l.rgba[i * 4 + 2] != 0.0f;
    }
    covered += a;
    lit += rgb;
  }
  if (covered == 0)
    std::fprintf(stderr,
                 "shadelab: warning: nothing of %s is in view (no pixel is covered); check the scene's scale, "
                 "the camera's position and its near and far planes\n",
                 sceneName.c_str());
  else if (radiance && lit == 0)
    std::fprintf(stderr,
                 "shadelab: warning: the image of %s is black in every pixel; check the lights' positions and "
                 "intensities, and the scene's scale against them\n",
                 sceneName.c_str());
}

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// -v: where the time went, phase by phase.
class PhaseTimer {
public:
  explicit PhaseTimer(bool enabled) : enabled_(enabled) {}
  void mark(const char* phase)
  {
    const auto now = Clock::now();
    if (enabled_)
      text_ += std::string(text_.empty() ? "" : ", ") + phase + " " +
               std::to_string(std::chrono::duration<double>(now - last_).count()).substr(0, 5) + " s";
    last_ = now;
  }
  // With what the process read (every file: the scene, caches, shaders; /proc/self/io's rchar,
  // plus the scene's mapped files, which no read call sees) and its peak resident memory.
  void print(uint64_t mappedBytes) const
  {
    if (!enabled_) return;
    std::string extra;
    std::ifstream io("/proc/self/io");
    for (std::string key; io >> key;)
      if (key == "rchar:") {
        double bytes = 0;
        io >> bytes;
        extra += ", read " + formatMebibytes(bytes + double(mappedBytes));
        break;
      }
    rusage usage{};
    if (getrusage(RUSAGE_SELF, &usage) == 0) extra += ", peak memory " + formatMebibytes(double(usage.ru_maxrss) * 1024.0);
    std::fprintf(stderr, "shadelab: timings: %s%s\n", text_.c_str(), extra.c_str());
  }
  static std::string formatMebibytes(double bytes)
  {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.1f MiB", bytes / 1048576.0);
    return buf;
  }

private:
  bool enabled_;
  Clock::time_point last_ = Clock::now();
  std::string text_;
};

void runRender(const RenderArgs& a)
{
  const auto start = Clock::now();
  PhaseTimer timer(a.verbose);
  if (a.width < 1 || a.height < 1)
    throw UsageError("-W/-H: the image size must be positive, got " + std::to_string(a.width) + "x" + std::to_string(a.height));
  const auto shading = parseShading(a.shading);
  if (!shading) throw UsageError("--shading " + a.shading + ": expected flat, gouraud or phong");
  const auto interpolation = parseInterpolation(a.interpolation);
  if (!interpolation) throw UsageError("--interpolation " + a.interpolation + ": expected perspective or affine");
  if (a.math != "precise" && a.math != "native") throw UsageError("--math " + a.math + ": expected precise or native");
  if (a.exrType != "half" && a.exrType != "float") throw UsageError("--exr-type " + a.exrType + ": expected half or float");
  const auto compression = parseExrCompression(a.exrCompression);
  if (!compression) throw UsageError("--exr-compression " + a.exrCompression + ": expected none, rle, zip or piz");
  if (a.tessellation < 2 || a.tessellation > 4096)
    throw UsageError("--tessellation " + std::to_string(a.tessellation) + ": expected 2 to 4096 rings");
  const auto output = parseOutput(a.show);
  if (!output) throw UsageError("--show " + a.show + ": expected radiance, uv or normal");
  const AovSet aovs = a.aov.empty() ? 0 : parseAovList(a.aov);
  if (aovs && a.compare) throw UsageError("--aov writes the layers of one render; it does not apply to --compare");
  const auto curve = parseToneCurve(a.tonemap);
  if (!curve) throw UsageError("--tonemap " + a.tonemap + ": expected clamp, reinhard or aces");
  if (a.renderer != "raster" && a.renderer != "ray") throw UsageError("--renderer " + a.renderer + ": expected raster or ray");
  const bool ray = a.renderer == "ray";
  const auto filter = parsePixelFilter(a.filter);
  if (!filter) throw UsageError("--filter " + a.filter + ": expected box, tent, gaussian or mitchell");
  if (a.maxDepth < 1 || a.maxDepth > kMaxRayDepth)
    throw UsageError("--max-depth " + std::to_string(a.maxDepth) + ": expected 1 (camera rays only) to " +
                     std::to_string(kMaxRayDepth));
  checkSampling(a.spp, *filter);
  if (!ray && (a.maxDepth != 4 || a.noShadows || a.instancing != "auto"))
    throw UsageError("--max-depth, --no-shadows and --instancing apply to --renderer ray");
  if (a.instancing != "auto" && a.instancing != "on" && a.instancing != "off")
    throw UsageError("--instancing " + a.instancing + ": expected auto, on or off");
  if (ray && (*shading != Shading::Phong || *interpolation != Interpolation::Perspective))
    throw UsageError(
      "--shading and --interpolation apply to --renderer raster: the ray tracer shades every hit with its "
      "exact (spheres) or interpolated (triangles) normal");
  if (ray && a.compare && *output != Output::Radiance) throw UsageError("--compare with --renderer ray compares radiance");

  // A part of the image, and frames (docs/farm.md).
  const std::optional<PixelRegion> region = parseRegion(a);
  if (region && a.compare) throw UsageError("--tile and --region render part of one image; they do not apply to --compare");
  if (region && !a.png.empty())
    throw UsageError(
      "--png previews a whole image: write the tiles' EXRs and merge them (shadelab merge TILES... -o OUT.exr --png OUT.png)");
  std::optional<std::pair<int64_t, int64_t>> frames;
  if (!a.frames.empty()) frames = parseFrameRange(a.frames);
  if (a.frame && !frames) throw UsageError("--frame F picks one frame of --frames A:B: give both");
  if (a.frame && (*a.frame < frames->first || *a.frame > frames->second))
    throw UsageError("--frame " + std::to_string(*a.frame) + " is not in --frames " + a.frames);
  if (a.orbit != 0.0 && !frames) throw UsageError("--orbit turns the camera from frame to frame: it needs --frames A:B");
  if (frames && a.compare) throw UsageError("--frames renders a sequence of images; it does not apply to --compare");
  const int64_t firstFrame = a.frame ? *a.frame : frames ? frames->first : 0;
  const int64_t lastFrame = a.frame ? *a.frame : frames ? frames->second : 0;
  for (const auto& [option, name] : {std::pair{"-o", a.output}, std::pair{"--png", a.png}})
    if (lastFrame > firstFrame && !name.empty() && !hasFrameNumber(name))
      throw UsageError(std::string(option) + " " + name +
                       ": a sequence of frames needs a run of # in the file's name for the frame number (OUT.####.exr)");

  // Fail before any work when the outputs cannot be written or would overwrite an input.
  checkWritable(frameName(a.output, firstFrame));
  if (!a.png.empty()) {
    checkWritable(frameName(a.png, firstFrame));
    checkPngSize(a.png, uint64_t(a.width) * (a.compare ? (a.renderer == "ray" ? 2u : 3u) : 1u), uint64_t(a.height));
  }
  checkDistinctFiles({{"-o", frameName(a.output, firstFrame)}, {"--png", frameName(a.png, firstFrame)}},
                     {{"SCENE", a.scene == "default" ? std::string() : a.scene}, {"--brdf", a.brdf}});

  const bool builtinScene = a.scene.empty() || a.scene == "default";
  if (builtinScene && a.sceneIndex)
    throw UsageError("--scene picks one of a glTF file's scenes; the built-in default scene has only one");
  if (!builtinScene) checkInputFile("SCENE", a.scene);
  checkInputFile("--brdf", a.brdf);
  // glTF materials are metallic-roughness, which ggx is; the default scene shows Blinn-Phong.
  const BrdfModel model = resolveModel(!a.brdf.empty() ? a.brdf : builtinScene ? "blinn-phong" : "ggx");
  if (a.verbose)
    for (const std::string& note : model.notes)
      std::fprintf(stderr, "shadelab: %s\n", note.c_str());

  // The built-in spheres are checked against the device before they are built (a file's scene is
  // read and checked first, so a bad file costs no device start).
  std::optional<Context> device;
  auto startDevice = [&] {
    device.emplace(ContextOptions{.validation = a.validate, .device = a.device, .gpuTimeoutSeconds = a.timeout});
    timer.mark("device");
  };
  if (builtinScene) {
    checkTessellationFitsHost(a.tessellation);
    startDevice();
    checkTessellationFitsDevice(a.tessellation, *device);
  }
  Scene scene = builtinScene ? makeDefaultScene({.tessellation = uint32_t(a.tessellation)})
                             : loadGltf(a.scene, GltfOptions{.scene = a.sceneIndex});
  for (const std::string& w : scene.warnings)
    std::fprintf(stderr, "shadelab: warning: %s\n", w.c_str());
  const float aspect = float(a.width) / float(a.height);
  if (scene.lights.empty()) scene.lights = defaultLightRig(scene.worldBounds());
  const Camera camera = chooseCamera(scene, a.camera, aspect);
  if (!a.sweep.empty() && !builtinScene && !frames)
    throw UsageError(
      "--sweep varies the sphere grid of the default scene (or, with --frames, every instance from frame to "
      "frame); it does not apply to " +
      a.scene + " alone");
  // The parameters of frame f: with --frames, a --sweep runs from its first value at the first
  // frame to its last at the last.
  auto paramsAt = [&](int64_t f) {
    auto p = instanceParams(scene, model, a.params);
    if (a.sweep.empty()) return p;
    if (!frames) {
      applySweep(model, scene, a.sweep, p);
    } else {
      const int64_t span = frames->second - frames->first;
      applySweep(model, scene, a.sweep, p, span > 0 ? float(double(f - frames->first) / double(span)) : 0.0f);
    }
    return p;
  };
  auto params = paramsAt(firstFrame);
  const Bounds sceneBounds = scene.worldBounds();
  const glm::vec3 sceneCentre = sceneBounds.empty() ? glm::vec3(0.0f) : 0.5f * (sceneBounds.min + sceneBounds.max);
  timer.mark("setup");
  if (!device) startDevice();
  Context& ctx = *device;
  const uint32_t maxDim = ctx.limits().maxImageDimension2D;
  if (a.width > maxDim || a.height > maxDim)
    throw UsageError("-W/-H: " + std::to_string(a.width) + "x" + std::to_string(a.height) + " exceeds " + ctx.deviceInfo().name +
                     "'s maxImageDimension2D of " + std::to_string(maxDim));

  const bool floatOut = a.exrType == "float";

  std::optional<RasterRenderer> raster;  // not for a ray-traced render alone
  RenderOptions options{.width = uint32_t(a.width),
                        .height = uint32_t(a.height),
                        .shading = *shading,
                        .interpolation = *interpolation,
                        .output = *output,
                        .colorFormat = floatOut || a.compare ? vk::Format::eR32G32B32A32Sfloat : vk::Format::eR16G16B16A16Sfloat,
                        .nativeMath = a.math == "native",
                        .samplesPerPixel = uint32_t(a.spp),
                        .filter = *filter,
                        .aovs = aovs,
                        // One image: on a CPU device the 4x targets' first touch costs more than the
                        // pass saves (docs/sampling.md, "MSAA").
                        .allowMsaa = ctx.deviceInfo().type != vk::PhysicalDeviceType::eCpu,
                        .region = region};
  std::optional<RayTracer> tracer;
  const bool progress = ray && isatty(STDERR_FILENO);
  RayRenderOptions rayOptions{.width = uint32_t(a.width),
                              .height = uint32_t(a.height),
                              .samplesPerPixel = uint32_t(a.spp),
                              .filter = *filter,
                              .maxDepth = uint32_t(a.maxDepth),
                              .shadows = !a.noShadows,
                              .output = *output,
                              .nativeMath = a.math == "native",
                              .aovs = aovs,
                              // As the raster path's RGBA16F target: half bits straight into the EXR.
                              .halfImage = !floatOut && !a.compare && !aovs,
                              .region = region,
                              .progress = [progress](double done) {
                                if (progress) std::fprintf(stderr, "\rshadelab: ray tracing %3d%%", int(done * 100.0 + 0.5));
                              }};
  if (ray) {
    tracer.emplace(ctx, SL_RAY_DIRECT_MAX,
                   a.instancing == "on"    ? Instancing::On
                   : a.instancing == "off" ? Instancing::Off
                                           : Instancing::Auto);
    tracer->setScene(scene, model, params);
    const RayScene& rs = tracer->rayScene();
    if (a.verbose && tracer->tracesDirectly())
      std::fprintf(stderr,
                   "shadelab: %llu triangles and %llu spheres without a BVH: camera, shadow and sphere mirror rays "
                   "test their block's, light cell's and sphere cell's candidates, other rays every primitive\n",
                   (unsigned long long)rs.triangles, (unsigned long long)rs.spheres);
    else if (a.verbose && rs.instanced())
      std::fprintf(stderr,
                   "shadelab: two-level BVH: %zu instances over %llu meshes' bottom BVHs, %llu triangles (%llu stored) "
                   "and %llu spheres: %zu nodes, depth %u, built in %.3f s\n",
                   rs.records.size(), (unsigned long long)rs.meshes, (unsigned long long)rs.triangles,
                   (unsigned long long)rs.storedTriangles, (unsigned long long)rs.spheres, rs.nodes.size(), rs.depth,
                   rs.buildSeconds);
    else if (a.verbose)
      std::fprintf(stderr, "shadelab: BVH of %llu triangles and %llu spheres: %zu nodes, depth %u, built in %.3f s\n",
                   (unsigned long long)rs.triangles, (unsigned long long)rs.spheres, rs.nodes.size(), rs.depth, rs.buildSeconds);
  }
  if (!ray || a.compare) {
    raster.emplace(ctx);
    raster->setScene(scene, model, params);
  }
  timer.mark("scene");
  if (raster) raster->preparePipeline(camera, options);
  timer.mark("pipeline");

  for (int64_t f = firstFrame; f <= lastFrame; ++f) {
    const std::string outPath = frameName(a.output, f), pngPath = frameName(a.png, f);
    const Camera frameCamera = frames && a.orbit != 0.0 ? orbited(camera, sceneCentre, double(f) * a.orbit) : camera;
    if (f > firstFrame && !a.sweep.empty()) {
      params = paramsAt(f);
      if (tracer) tracer->setScene(scene, model, params);
      if (raster) raster->setScene(scene, model, params);
    }
    const auto renderStart = Clock::now();
    std::vector<ExrLayer> layers;
    RenderedImage image;
    Comparison comparison;
    uint32_t nonFinite = 0;
    if (a.compare) {
      std::vector<RenderedImage> panels;
      if (ray) {
        panels.push_back(raster->render(frameCamera, options));
        panels.push_back(tracer->render(frameCamera, rayOptions));
      } else {
        for (Shading s : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
          options.shading = s;
          panels.push_back(raster->render(frameCamera, options));
        }
      }
      for (const RenderedImage& p : panels)
        nonFinite += p.nonFiniteCount;
      comparison = compose(panels, ray ? 0 : 2);
      layers = {ExrLayer{"", comparison.width, comparison.height, comparison.sideBySide.data()},
                ExrLayer{"difference", comparison.width, comparison.height, comparison.difference.data()}};
    } else {
      image = ray ? tracer->render(frameCamera, rayOptions) : raster->render(frameCamera, options);
      nonFinite = image.nonFiniteCount;
      layers = {ExrLayer{"", image.width, image.height, image.rgba.empty() ? nullptr : image.rgba.data(),
                         image.rgbaHalf.empty() ? nullptr : image.rgbaHalf.data()}};
    }
    if (progress) std::fprintf(stderr, "\n");
    const double renderSeconds = secondsSince(renderStart);
    timer.mark("draw+readback");
    // A tile may rightly show nothing; the whole image is checked when the tiles are merged.
    if (!region) warnIfDegenerate(layers[0], *output == Output::Radiance, scene.name);
    if (nonFinite > 0)
      std::fprintf(stderr, "shadelab: warning: model '%s' returned NaN or Inf in %u pixels%s; those values were replaced by 0\n",
                   model.name.c_str(), nonFinite, a.compare ? " (summed over the panels)" : "");

    const CameraMatrices cam = cameraMatrices(frameCamera, aspect);
    const std::string shadingName = a.compare ? std::string(ray ? "phong|ray" : "flat|gouraud|phong")
                                    : ray     ? std::string("ray")
                                              : std::string(toString(*shading));
    ExrAttributes attributes = {
      {"shadelabVersion", std::string(SHADELAB_VERSION) + " (" + SHADELAB_GIT_HASH + ")"},
      {"device", ctx.deviceInfo().name},
      {"driverVersion",
       ctx.deviceInfo().driverName + " " + ctx.deviceInfo().driverVersionString() + " (" + ctx.deviceInfo().driverInfo + ")"},
      {"brdf", model.name},
      {"renderer", a.compare && ray ? std::string("raster|ray") : a.renderer},
      {"shading", shadingName},
      {"output", std::string(toString(*output))},
      {"interpolation", std::string(toString(*interpolation))},
      {"math", a.math},
      {"scene", scene.name},
      {"worldToCamera", cam.worldToCamera},
      {"projection", cam.projection},
      {"worldToNDC", cam.worldToClip},
      {"renderTimeSeconds", renderSeconds},
    };
    attributes["spp"] = double(a.spp);
    attributes["filter"] = a.filter;
    if (ray) {
      attributes["maxDepth"] = double(a.maxDepth);
      attributes["shadows"] = std::string(a.noShadows ? "off" : "on");
    }
    // What a tile's settings must share with the others' (shadelab merge compares every attribute
    // but the per-tile ones): the parameters, which the matrices and names above do not show.
    std::string settings;
    for (const std::string& p : a.params)
      settings += (settings.empty() ? "" : " ") + std::string("--param ") + p;
    if (!a.sweep.empty()) settings += (settings.empty() ? "" : " ") + std::string("--sweep ") + a.sweep;
    settings += (settings.empty() ? "" : " ") + std::string("--tessellation ") + std::to_string(a.tessellation);
    if (a.sceneIndex) settings += " --scene " + std::to_string(*a.sceneIndex);
    if (!a.camera.empty()) settings += " --camera " + a.camera;
    attributes["shadelabSettings"] = settings;
    if (frames) {
      attributes["frame"] = double(f);
      if (a.orbit != 0.0) attributes["orbitDegreesPerFrame"] = a.orbit;
    }
    if (region) {
      attributes["shadelabRegion"] = std::to_string(region->x0) + "," + std::to_string(region->y0) + "," +
                                     std::to_string(region->x1) + "," + std::to_string(region->y1);
      if (!a.tile.empty()) attributes["shadelabTile"] = a.tile;
    }
    // The preview is encoded on a second thread while OpenEXR compresses.
    std::future<void> png;
    if (!pngPath.empty())
      png = std::async(std::launch::async, [&] {
        const ExrLayer& l = layers[0];
        if (l.rgbaHalf)
          writePngPreview(pngPath, l.width, l.height, l.rgbaHalf, ToneMap{.exposure = a.exposure, .curve = *curve});
        else
          writePngPreview(pngPath, l.width, l.height, l.rgba, ToneMap{.exposure = a.exposure, .curve = *curve});
      });
    const std::optional<ExrWindow> window =
      region ? std::optional(ExrWindow{uint32_t(a.width), uint32_t(a.height), region->x0, region->y0}) : std::nullopt;
    writeExr(outPath, layers, floatOut ? ExrPixelType::Float : ExrPixelType::Half, attributes, *compression,
             aovs ? aovChannels(image.aovs, aovs) : std::vector<ExrChannel>{}, window);
    if (png.valid()) png.get();
    timer.mark("exr+png");
    if (f == lastFrame) timer.print(scene.mappedBytes);

    const uint32_t messages = ctx.validationLog().count;
    std::printf("shadelab: wrote %s%s%s (%ux%u, %s, %s shading) in %.3f s (render %.3f s) on %s\n", outPath.c_str(),
                pngPath.empty() ? "" : " and ", pngPath.c_str(), layers[0].width, layers[0].height, model.name.c_str(),
                shadingName.c_str(), secondsSince(start), renderSeconds, ctx.deviceInfo().name.c_str());
    if (messages > 0) throw Error("the validation layer reported " + std::to_string(messages) + " messages (see above)");
  }
}

}  // namespace

void addRenderCommand(CLI::App& app)
{
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene (the built-in default scene without SCENE) to an HDR EXR");
  cmd->add_option("SCENE", args->scene, "A .gltf or .glb file; omitted (or 'default'): the built-in 5x5 sphere grid");
  cmd->add_option("--camera", args->camera, "The file's camera to render: an index or a name (default: the first)");
  cmd->add_option("--scene", args->sceneIndex, "The glTF scene to render (default: the file's default scene)");
  cmd->add_option("-o,--output", args->output, "Output EXR file")->required();
  cmd->add_option("--png", args->png, "Also write a tone-mapped PNG preview here");
  cmd->add_option("-W,--width", args->width, "Image width in pixels")->capture_default_str();
  cmd->add_option("-H,--height", args->height, "Image height in pixels")->capture_default_str();
  cmd
    ->add_option(
      "--brdf", args->brdf,
      "Lighting model: a name from 'shadelab brdfs', a .brdf file or a MERL .binary file (default: blinn-phong for the default "
      "scene, ggx for glTF)")
    ->check(nonEmpty());
  cmd->add_option("--param", args->params, "Set a model parameter, NAME=VALUE (repeatable); overrides every material");
  cmd->add_option("--shading", args->shading, "Shading frequency: flat, gouraud or phong")->capture_default_str();
  cmd->add_option("--interpolation", args->interpolation, "Varying interpolation: perspective or affine")->capture_default_str();
  cmd->add_option("--show", args->show, "What to write: radiance, or uv / normal to inspect the interpolated varyings")
    ->capture_default_str();
  cmd->add_flag(
    "--compare", args->compare,
    "Flat, Gouraud and Phong side by side (3W x H), with each one's difference from Phong in the EXR layer 'difference'");
  cmd->add_option("--sweep", args->sweep, "NAME=FROM:TO: vary one parameter across the sphere grid's columns (default scene)");
  cmd
    ->add_option("--tessellation", args->tessellation,
                 "Latitude rings of the built-in spheres (raster; the ray tracer's are exact)")
    ->capture_default_str();
  cmd
    ->add_option("--renderer", args->renderer,
                 "raster, or ray: the Whitted ray tracer (exact spheres, shadows, mirror reflection)")
    ->capture_default_str();
  cmd->add_option("--max-depth", args->maxDepth, "Ray tracer: ray segments per path (1: camera rays only)")
    ->capture_default_str();
  cmd->add_option("--spp", args->spp, "Samples per pixel, anti-aliasing at every shading frequency (1: the pixel's centre)")
    ->capture_default_str();
  cmd->add_option("--filter", args->filter, "Pixel reconstruction filter: box, tent, gaussian or mitchell (docs/sampling.md)")
    ->capture_default_str();
  cmd
    ->add_option("--instancing", args->instancing,
                 "Ray tracer: auto, on or off: meshes once each under a BVH of their instances (auto: where copies hold "
                 "at least half of 2^21 or more triangles)")
    ->capture_default_str();
  cmd->add_flag("--no-shadows", args->noShadows,
                "Ray tracer: no shadow rays (every light reaches every point, as in the raster path)");
  cmd
    ->add_option("--math", args->math,
                 "The model's pow, log, acos, ...: precise (shadelab's, a few ulp) or native (the device's)")
    ->capture_default_str();
  cmd->add_option("--exr-type", args->exrType, "EXR channel type: half or float")->capture_default_str();
  cmd->add_option("--exr-compression", args->exrCompression, "EXR compression: none, rle, zip (zlib level 1) or piz")
    ->capture_default_str();
  cmd->add_option("--exposure", args->exposure, "PNG preview exposure in stops")
    ->capture_default_str()
    ->check(finiteNumber(-64, 64));
  cmd->add_option("--aov", args->aov,
                  "Auxiliary EXR layers, comma-separated: depth, position, normal, albedo, uv, instance, material, nonfinite");
  cmd->add_option("--tonemap", args->tonemap, "PNG preview tone curve: clamp, reinhard or aces (docs/cli.md)")
    ->capture_default_str();
  cmd->add_option("--device", args->device, "Vulkan device: an index from 'shadelab devices' or a name substring");
  cmd->add_option("--timeout", args->timeout, "Seconds to wait for the device before giving up (a shader that never ends)")
    ->capture_default_str()
    ->check(finiteNumber(0, kMaxTimeoutSeconds, true));
  cmd->add_flag("--validate", args->validate, "Enable the Khronos validation layer; any message fails the run");
  cmd->add_option("--tile", args->tile, "K/N: render only the K-th of N bands of rows (merge the tiles with 'shadelab merge')");
  cmd->add_option("--region", args->region, "X0,Y0,X1,Y1: render only these pixels (X1, Y1 excluded); an EXR of that box");
  cmd->add_option("--frames", args->frames,
                  "A:B: render frames A to B, each to -o's name with its #s replaced by the frame number");
  cmd->add_option("--frame", args->frame, "F: render only frame F of --frames A:B (what one task of a farm does)");
  cmd->add_option("--orbit", args->orbit, "With --frames: turn the camera DEG degrees per frame about the scene's vertical axis")
    ->check(finiteNumber(-360.0, 360.0));
  cmd->add_flag("-v,--verbose", args->verbose, "Print notes while working");
  cmd->callback([args] { runRender(*args); });
}

}  // namespace shadelab
