// shadelab brdf eval: a model's f_r on the device over angles (or ranges of them), as CSV.
#include <cmath>
#include <cstdio>

#include "brdf/angles.h"
#include "brdf/model.h"
#include "commands.h"
#include "error.h"
#include "options.h"
#include "render/brdf_eval.h"

namespace shadelab {
namespace {

struct EvalArgs {
  std::string model;
  std::vector<std::string> params;
  std::string thetaIn, phiIn = "0", thetaOut, phiOut;
  std::string device;
  bool validate = false;
  double timeout = 120.0;
};

// "DEG" or "A:B:STEP" (A to B inclusive, STEP > 0) in degrees; UsageError naming the option.
std::vector<double> parseAngles(const std::string& option, const std::string& text)
{
  auto number = [&](const std::string& s) {
    size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size() || !std::isfinite(v))
      throw UsageError(option + " " + text + ": '" + s + "' is not a number of degrees (expected DEG or A:B:STEP)");
    return v;
  };
  std::vector<std::string> parts;
  size_t start = 0;
  for (size_t colon; (colon = text.find(':', start)) != std::string::npos; start = colon + 1)
    parts.push_back(text.substr(start, colon - start));
  parts.push_back(text.substr(start));
  if (parts.size() == 1) return {number(parts[0])};
  if (parts.size() != 3) throw UsageError(option + " " + text + ": expected DEG or A:B:STEP");
  const double a = number(parts[0]), b = number(parts[1]), step = number(parts[2]);
  if (step <= 0.0) throw UsageError(option + " " + text + ": the step must be positive");
  if (b < a) throw UsageError(option + " " + text + ": the end is below the start");
  if ((b - a) / step > 1e6) throw UsageError(option + " " + text + ": more than a million angles");
  std::vector<double> v;
  for (int64_t i = 0; a + double(i) * step <= b + 1e-9 * step; ++i)
    v.push_back(a + double(i) * step);
  return v;
}

void runEval(const EvalArgs& a)
{
  checkInputFile("MODEL", a.model);
  const BrdfModel model = resolveModel(a.model);
  ParamValues values = defaultValues(model);
  for (const std::string& p : a.params)
    applyParamAssignment(model, values, p);
  const auto thetaIn = parseAngles("--theta-in", a.thetaIn), phiIn = parseAngles("--phi-in", a.phiIn);
  const auto thetaOut = parseAngles("--theta-out", a.thetaOut), phiOut = parseAngles("--phi-out", a.phiOut);
  const double total = double(thetaIn.size()) * phiIn.size() * thetaOut.size() * phiOut.size();
  if (total > 16e6)
    throw UsageError("--theta-in/--phi-in/--theta-out/--phi-out: " + std::to_string(int64_t(total)) +
                     " combinations; at most 16 million");
  std::vector<BrdfSample> samples;
  samples.reserve(size_t(total));
  for (double ti : thetaIn)
    for (double pi : phiIn)
      for (double to : thetaOut)
        for (double po : phiOut)
          samples.push_back({.L = directionFromDegrees(ti, pi), .V = directionFromDegrees(to, po)});

  Context ctx(ContextOptions{.validation = a.validate, .device = a.device, .gpuTimeoutSeconds = a.timeout});
  BrdfEvaluator eval(ctx, model);
  const std::vector<glm::vec3> f = eval.evaluate(samples, {values});
  std::printf("theta_in,phi_in,theta_out,phi_out,r,g,b\n");
  size_t i = 0, nonFinite = 0;
  for (double ti : thetaIn)
    for (double pi : phiIn)
      for (double to : thetaOut)
        for (double po : phiOut) {
          const glm::vec3 v = f[i++];
          nonFinite += !std::isfinite(v.r) || !std::isfinite(v.g) || !std::isfinite(v.b);
          std::printf("%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", ti, pi, to, po, double(v.r), double(v.g), double(v.b));
        }
  if (nonFinite > 0)
    std::fprintf(stderr,
                 "shadelab: warning: model '%s' returned NaN or Inf for %zu of %zu direction pairs (nan/inf in the CSV)\n",
                 model.name.c_str(), nonFinite, f.size());
  if (const uint32_t messages = ctx.validationLog().count; messages > 0)
    throw Error("the validation layer reported " + std::to_string(messages) + " messages (see above)");
}

}  // namespace

void addBrdfCommand(CLI::App& app)
{
  CLI::App* brdf = app.add_subcommand("brdf", "Work with one lighting model");
  brdf->require_subcommand(1);
  auto args = std::make_shared<EvalArgs>();
  CLI::App* eval =
    brdf->add_subcommand("eval",
                         "Evaluate f_r on the device and print CSV (theta_in,phi_in,theta_out,phi_out,r,g,b), angles in degrees "
                         "from the normal, azimuths from the tangent; each angle takes DEG or a range A:B:STEP");
  eval->add_option("model", args->model, "A built-in model name, a .brdf file or a MERL .binary file")
    ->required()
    ->check(nonEmpty());
  eval->add_option("--param", args->params, "NAME=VALUE, repeatable (see 'shadelab brdfs')");
  eval->add_option("--theta-in", args->thetaIn, "Polar angle of L, degrees (DEG or A:B:STEP)")->required();
  eval->add_option("--phi-in", args->phiIn, "Azimuth of L, degrees (default 0)");
  eval->add_option("--theta-out", args->thetaOut, "Polar angle of V, degrees")->required();
  eval->add_option("--phi-out", args->phiOut, "Azimuth of V, degrees")->required();
  eval->add_option("--device", args->device, "Vulkan device: an index from 'shadelab devices' or a name substring");
  eval->add_flag("--validate", args->validate, "Enable the Khronos validation layer; any message fails the run");
  eval->add_option("--timeout", args->timeout, "Seconds to wait for the device before giving up (a model that never ends)")
    ->capture_default_str()
    ->check(finiteNumber(0, kMaxTimeoutSeconds, true));
  eval->callback([args] { runEval(*args); });
  addBrdfPlotCommand(*brdf);
}

}  // namespace shadelab
