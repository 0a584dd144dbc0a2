// shadelab bench: the model x shading matrix timed on one device, as a table and a JSON report;
// --compare: two reports side by side, or more (a fleet) in one table, a column per device.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "bench/compare.h"
#include "bench/runner.h"
#include "render/ray_tracer.h"
#include "brdf/model.h"
#include "commands.h"
#include "error.h"
#include "image/atomic_file.h"
#include "options.h"
#include "vk/context.h"

namespace shadelab {
namespace {

struct BenchArgs {
  std::string scene;
  std::vector<std::string> brdfs{"blinn-phong"};
  std::vector<std::string> shadings{"phong"};
  std::vector<std::string> interpolations{"perspective"};
  int64_t width = 1920, height = 1080;
  int64_t frames = 30;
  double duration = 0.0;
  int64_t warmup = 3;
  int64_t tessellation = 32;
  int64_t lights = 0;
  std::string format = "rgba16f";
  std::string math = "precise";
  std::string renderer = "raster";
  int64_t spp = 1, maxDepth = 4;
  std::string filter = "gaussian";
  std::string device;
  std::string json;
  std::vector<std::string> compare;
  bool validate = false;
  double timeout = 120.0;
};

std::string readFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// "all" expands to every choice; anything else is checked against them.
std::vector<std::string> expandList(const std::vector<std::string>& given, const std::vector<std::string>& all,
                                    const char* option)
{
  if (given.size() == 1 && given[0] == "all") return all;
  for (const std::string& g : given)
    if (std::find(all.begin(), all.end(), g) == all.end() && std::string(option) != "--brdf")
      throw UsageError(std::string(option) + " " + g + ": not one of the choices (or all)");
  return given;
}

void runCompare(const BenchArgs& a)
{
  std::vector<BenchReport> reports;
  for (const std::string& path : a.compare)
    reports.push_back(reportFromJson(readFile(path), path));
  if (reports.size() == 2)
    std::fputs(formatComparison(compareReports(reports[0], reports[1]), a.compare[0], a.compare[1]).c_str(), stdout);
  else
    std::fputs(formatFleet(compareFleet(reports), a.compare).c_str(), stdout);
}

void runBenchCommand(const BenchArgs& a)
{
  if (!a.compare.empty()) return runCompare(a);
  if (a.width < 1 || a.height < 1 || a.width > 65536 || a.height > 65536)
    throw UsageError("-W/-H: the image size must be positive, got " + std::to_string(a.width) + "x" + std::to_string(a.height));
  if (a.frames < 1 || a.warmup < 0) throw UsageError("--frames must be at least 1 and --warmup at least 0");
  if (a.tessellation < 2 || a.tessellation > 4096)
    throw UsageError("--tessellation " + std::to_string(a.tessellation) + ": expected 2 to 4096 rings");
  if (a.lights < 0 || a.lights > 4096)
    throw UsageError("--lights " + std::to_string(a.lights) + ": expected 0 (the scene's own) to 4096");
  if (!a.json.empty()) {
    checkWritable(a.json);
    std::vector<NamedPath> inputs{{"SCENE", a.scene == "default" ? std::string() : a.scene}};
    for (const std::string& b : a.brdfs)
      inputs.push_back({"--brdf", b});
    checkDistinctFiles({{"--json", a.json}}, inputs);
  }

  if (a.scene != "default") checkInputFile("SCENE", a.scene);
  for (const std::string& b : a.brdfs)
    checkInputFile("--brdf", b);

  BenchSettings s;
  s.scene = a.scene.empty() ? "default" : a.scene;
  std::vector<std::string> allModels;
  for (const BrdfModel& m : builtinModels())
    allModels.push_back(m.name);
  s.brdfs = expandList(a.brdfs, allModels, "--brdf");
  s.shadings = expandList(a.shadings, {"flat", "gouraud", "phong"}, "--shading");
  s.interpolations = expandList(a.interpolations, {"perspective", "affine"}, "--interpolation");
  s.width = uint32_t(a.width);
  s.height = uint32_t(a.height);
  s.frames = uint32_t(a.frames);
  s.durationSeconds = a.duration;
  s.warmupFrames = uint32_t(a.warmup);
  s.tessellation = uint32_t(a.tessellation);
  s.lights = uint32_t(a.lights);
  s.colorFormat = a.format;
  s.math = a.math;
  if (a.renderer != "raster" && a.renderer != "ray") throw UsageError("--renderer " + a.renderer + ": expected raster or ray");
  const auto filter = parsePixelFilter(a.filter);
  if (!filter) throw UsageError("--filter " + a.filter + ": expected box, tent, gaussian or mitchell");
  checkSampling(a.spp, *filter);
  s.filter = a.filter;
  if (a.maxDepth < 1 || a.maxDepth > kMaxRayDepth)
    throw UsageError("--max-depth " + std::to_string(a.maxDepth) + ": expected 1 to " + std::to_string(kMaxRayDepth));
  if (a.renderer == "raster" && a.maxDepth != 4) throw UsageError("--max-depth applies to --renderer ray");
  s.renderer = a.renderer;
  s.spp = uint32_t(a.spp);
  s.maxDepth = uint32_t(a.maxDepth);

  if (s.scene == "default") checkTessellationFitsHost(a.tessellation);
  Context ctx(ContextOptions{.validation = a.validate, .device = a.device, .gpuTimeoutSeconds = a.timeout});
  if (s.scene == "default") checkTessellationFitsDevice(a.tessellation, ctx);
  // The progress line is for a person watching; in a pipe or a log it would only be noise.
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  BenchProgressFn progress;
  if (tty)
    progress = [](const BenchProgress& p) {
      std::fprintf(stderr, "\r\033[Kshadelab bench: case %zu of %zu (%s), %.1f s elapsed", p.index + 1, p.count, p.name.c_str(),
                   p.elapsedSeconds);
      std::fflush(stderr);
    };
  const BenchReport report = runBench(ctx, s, progress);
  if (tty) std::fputs("\r\033[K", stderr);
  std::fputs(formatReport(report).c_str(), stdout);
  if (!a.json.empty()) {
    const std::string text = reportToJson(report);
    writeFileAtomically(a.json, text);
    std::printf("wrote %s\n", a.json.c_str());
  }
  if (report.validationMessages > 0)
    throw Error("the validation layer reported " + std::to_string(report.validationMessages) + " messages (see above)");
}

}  // namespace

void addBenchCommand(CLI::App& app)
{
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "Time the lighting model x shading matrix on a device (table and JSON report)");
  cmd->add_option("SCENE", args->scene, "glTF scene; omitted: the default 5x5 sphere grid");
  cmd->add_option("--brdf", args->brdfs, "Models, comma separated (names, .brdf or MERL .binary files), or all")
    ->delimiter(',')
    ->capture_default_str();
  cmd->add_option("--shading", args->shadings, "flat, gouraud, phong, comma separated, or all")
    ->delimiter(',')
    ->capture_default_str();
  cmd->add_option("--interpolation", args->interpolations, "perspective, affine, comma separated, or all")
    ->delimiter(',')
    ->capture_default_str();
  cmd->add_option("-W,--width", args->width, "Image width in pixels")->capture_default_str();
  cmd->add_option("-H,--height", args->height, "Image height in pixels")->capture_default_str();
  CLI::Option* frames = cmd->add_option("--frames", args->frames, "Timed frames per case")->capture_default_str();
  cmd->add_option("--duration", args->duration, "Seconds to time each case instead of --frames (at least 3 frames)")
    ->check(finiteNumber(0, 3600, true))
    ->excludes(frames);
  cmd->add_option("--warmup", args->warmup, "Untimed frames after the first draw")->capture_default_str();
  cmd->add_option("--tessellation", args->tessellation, "Default scene: latitude rings of each sphere")->capture_default_str();
  cmd->add_option("--lights", args->lights, "A ring of N point lights instead of the scene's lights (0: the scene's)")
    ->capture_default_str();
  cmd->add_option("--format", args->format, "Colour target: rgba16f (what render writes) or rgba32f")->capture_default_str();
  cmd->add_option("--math", args->math, "The models' pow, log, acos, ...: precise (shadelab's) or native (the device's own)")
    ->capture_default_str();
  cmd->add_option("--renderer", args->renderer, "raster, or ray: time the ray tracer (one case per model)")
    ->capture_default_str();
  cmd->add_option("--filter", args->filter, "Pixel filter of --spp: box, tent, gaussian or mitchell")->capture_default_str();
  cmd->add_option("--spp", args->spp, "Samples per pixel (anti-aliasing with --filter), both renderers")->capture_default_str();
  cmd->add_option("--max-depth", args->maxDepth, "Ray tracer: ray segments per path")->capture_default_str();
  cmd->add_option("--device", args->device, "Vulkan device: an index from 'shadelab devices' or a name substring");
  cmd->add_option("--json", args->json, "Also write the JSON report here (docs/bench.md)");
  cmd
    ->add_option("--compare", args->compare,
                 "Compare JSON reports instead of running: A B side by side, or more in one table (one column each)")
    ->expected(2, CLI::detail::expected_max_vector_size);
  cmd->add_option("--timeout", args->timeout, "Seconds to wait for one frame before giving up")
    ->capture_default_str()
    ->check(finiteNumber(0, kMaxTimeoutSeconds, true));
  cmd->add_flag("--validate", args->validate, "Enable the Khronos validation layer; any message fails the run");
  cmd->callback([args] { runBenchCommand(*args); });
}

}  // namespace shadelab
