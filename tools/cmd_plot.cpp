// shadelab brdf plot: models evaluated on the device, drawn by PLplot (docs/plots.md).
#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>

#include "brdf/model.h"
#include "commands.h"
#include "error.h"
#include "image/atomic_file.h"
#include "options.h"
#include "plot/plot_data.h"
#include "plot/plot_figure.h"
#include "vk/context.h"

namespace shadelab {
namespace {

struct PlotArgs {
  std::vector<std::string> models;
  std::vector<std::string> params;
  std::string kind, channel = "lum", quantity;
  std::optional<double> thetaIn;
  std::optional<double> phiIn;
  bool log = false;
  std::vector<std::string> outputs;
  std::string csv;
  uint32_t width = 800, height = 600;
  std::string device;
  bool validate = false;
  double timeout = 120.0;
};

constexpr size_t kMaxModels = 12, kMaxPanels = 4;

PlotKind parseKind(const std::string& s)
{
  for (PlotKind k : {PlotKind::Polar, PlotKind::Cartesian, PlotKind::Lobe3d, PlotKind::Slice, PlotKind::Albedo})
    if (toString(k) == s) return k;
  throw UsageError("--kind " + s + ": unknown plot kind; the kinds are polar, cartesian, lobe3d, slice, albedo");
}

PlotChannel parseChannel(const std::string& s)
{
  for (PlotChannel c : {PlotChannel::R, PlotChannel::G, PlotChannel::B, PlotChannel::Lum})
    if (toString(c) == s) return c;
  throw UsageError("--channel " + s + ": unknown channel; the channels are r, g, b, lum");
}

// --param [SCOPE:]NAME=VALUE: SCOPE a model's position among the arguments (1, 2, ...) or its
// name (every model listed under that name); without one, every listed model that has NAME.
void applyParams(const std::vector<std::string>& assignments, std::vector<PlotModel>& models)
{
  std::vector<std::map<std::string, std::string>> changed(models.size());
  for (const std::string& a : assignments) {
    const size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("--param " + a + ": expected NAME=VALUE, MODEL:NAME=VALUE or POSITION:NAME=VALUE");
    const size_t colon = a.substr(0, eq).find(':');
    const std::string scope = colon == std::string::npos ? "" : a.substr(0, colon);
    const std::string assignment = colon == std::string::npos ? a : a.substr(colon + 1);
    const std::string name = assignment.substr(0, assignment.find('='));
    std::vector<size_t> targets;
    if (scope.empty()) {
      for (size_t i = 0; i < models.size(); ++i)
        if (models[i].model.find(name) >= 0) targets.push_back(i);
      if (targets.empty()) throw UsageError("--param " + a + ": no model given has a parameter '" + name + "'");
    } else if (std::all_of(scope.begin(), scope.end(), [](unsigned char c) { return std::isdigit(c); })) {
      const size_t position = scope.size() > 3 ? 0 : std::stoul(scope);
      if (position < 1 || position > models.size())
        throw UsageError("--param " + a + ": position " + scope + " is not one of the " + std::to_string(models.size()) +
                         " models given");
      targets.push_back(position - 1);
    } else {
      for (size_t i = 0; i < models.size(); ++i)
        if (models[i].model.name == scope) targets.push_back(i);
      if (targets.empty()) throw UsageError("--param " + a + ": no model called '" + scope + "' is given");
    }
    for (size_t i : targets) {
      applyParamAssignment(models[i].model, models[i].values, assignment);
      changed[i][name] = assignment.substr(assignment.find('=') + 1);
    }
  }
  for (size_t i = 0; i < models.size(); ++i) {
    std::string set;
    for (const auto& [name, value] : changed[i])
      set += (set.empty() ? "" : ", ") + name + "=" + value;
    models[i].label = models[i].model.name + (set.empty() ? "" : " (" + set + ")");
  }
}

void runPlot(const PlotArgs& a)
{
  PlotOptions options{.kind = parseKind(a.kind), .channel = parseChannel(a.channel), .log = a.log};
  const PlotKind kind = options.kind;
  const bool incidentPlot = kind == PlotKind::Polar || kind == PlotKind::Cartesian || kind == PlotKind::Lobe3d;
  if (incidentPlot && !a.thetaIn)
    throw UsageError("--kind " + a.kind + " needs --theta-in DEG, the incident direction's angle from the normal");
  if (!incidentPlot && a.thetaIn)
    throw UsageError("--theta-in does not apply to --kind " + a.kind +
                     (kind == PlotKind::Slice ? " (the slice spans every theta_h and theta_d)" : " (its x axis is theta_in)"));
  if (kind == PlotKind::Slice && a.phiIn) throw UsageError("--phi-in does not apply to --kind slice (phi_d is 90 degrees)");
  if (!a.quantity.empty()) {
    if (!incidentPlot) throw UsageError("--quantity applies to --kind polar, cartesian and lobe3d");
    if (a.quantity != "fr" && a.quantity != "fr-cos") throw UsageError("--quantity " + a.quantity + ": expected fr or fr-cos");
    options.quantity = a.quantity == "fr" ? PlotQuantity::Fr : PlotQuantity::FrCos;
  }
  if (kind == PlotKind::Slice) options.quantity = PlotQuantity::Fr;
  options.thetaIn = a.thetaIn.value_or(0.0);
  options.phiIn = a.phiIn.value_or(0.0);
  if (a.models.size() > kMaxModels) throw UsageError("at most " + std::to_string(kMaxModels) + " models in one plot");
  if ((kind == PlotKind::Slice || kind == PlotKind::Lobe3d) && a.models.size() > kMaxPanels)
    throw UsageError("--kind " + a.kind + " draws a panel per model: at most " + std::to_string(kMaxPanels) + " models");

  std::vector<NamedPath> outputs, inputs;
  for (const std::string& o : a.outputs) {
    const bool exr = std::filesystem::path(o).extension() == ".exr";
    if (exr && kind != PlotKind::Slice) throw UsageError("-o " + o + ": only --kind slice writes an EXR (its f_r as floats)");
    if (!exr && !isFigureFormat(o))
      throw UsageError("-o " + o + ": brdf plot writes .png, .svg or .pdf" +
                       std::string(kind == PlotKind::Slice ? " (and .exr for the slice's values)" : ""));
    outputs.push_back({"-o", o});
  }
  if (!a.csv.empty()) outputs.push_back({"--csv", a.csv});
  std::vector<PlotModel> models;
  for (const std::string& m : a.models) {
    checkInputFile("MODEL", m);
    models.push_back({.model = resolveModel(m)});
    models.back().values = defaultValues(models.back().model);
    if (!models.back().model.builtin) inputs.push_back({"MODEL", m});
  }
  applyParams(a.params, models);
  checkDistinctFiles(outputs, inputs);
  for (const NamedPath& o : outputs)
    checkWritable(o.path);

  Context ctx(ContextOptions{.validation = a.validate, .device = a.device, .gpuTimeoutSeconds = a.timeout});
  const PlotData data = samplePlot(ctx, models, options);
  if (const uint32_t messages = ctx.validationLog().count; messages > 0)
    throw Error("the validation layer reported " + std::to_string(messages) + " messages (see above)");
  for (const PlotSeries& s : data.series)
    if (s.nonFinite > 0)
      std::fprintf(stderr, "shadelab: warning: model '%s' returned NaN or Inf at %s (%zu of %zu samples); plotted as gaps\n",
                   s.label.c_str(), nonFiniteRanges(data, s).c_str(), s.nonFinite, s.points.size());
  for (const std::string& o : a.outputs) {
    if (std::filesystem::path(o).extension() == ".exr")
      writeSliceExr(data, o);
    else
      drawPlot(data, o, a.width, a.height);
  }
  if (!a.csv.empty()) writePlotCsv(a.csv, data);
}

}  // namespace

void addBrdfPlotCommand(CLI::App& brdf)
{
  auto args = std::make_shared<PlotArgs>();
  CLI::App* plot = brdf.add_subcommand(
    "plot", "Plot models evaluated on the device: polar, cartesian, lobe3d, slice (theta_h/theta_d) or albedo (docs/plots.md)");
  plot->add_option("models", args->models, "Built-in model names, .brdf files or MERL .binary files, overlaid")
    ->required()
    ->check(nonEmpty());
  plot->add_option("--kind", args->kind, "polar, cartesian, lobe3d, slice or albedo")->required();
  plot->add_option("--theta-in", args->thetaIn, "Polar angle of the incident direction L, degrees (polar, cartesian, lobe3d)")
    ->check(finiteNumber(0.0, 90.0));
  plot->add_option("--phi-in", args->phiIn, "Azimuth of L, degrees (default 0)")->check(finiteNumber(-360.0, 360.0));
  plot->add_option("--param", args->params,
                   "[MODEL:|POSITION:]NAME=VALUE, repeatable; unscoped, it sets every model given that has NAME");
  plot->add_flag("--log", args->log, "A logarithmic value axis (polar and lobe3d: radius in decades, 4 shown)");
  plot->add_option("--channel", args->channel, "r, g, b or lum (Rec. 709 luminance)")->capture_default_str();
  plot->add_option("--quantity", args->quantity,
                   "fr or fr-cos: f_r, or f_r times the cosine of the outgoing angle (the default; polar, cartesian, lobe3d)");
  plot->add_option("-o,--output", args->outputs, "Output .png, .svg or .pdf (slice: also .exr), repeatable")->required();
  plot->add_option("--csv", args->csv, "Also write the plotted samples as CSV");
  plot->add_option("-W,--width", args->width, "Figure width in pixels (points for SVG and PDF); per panel for slice and lobe3d")
    ->capture_default_str()
    ->check(CLI::Range(64u, 8192u));
  plot->add_option("-H,--height", args->height, "Figure height")->capture_default_str()->check(CLI::Range(64u, 8192u));
  plot->add_option("--device", args->device, "Vulkan device: an index from 'shadelab devices' or a name substring");
  plot->add_flag("--validate", args->validate, "Enable the Khronos validation layer; any message fails the run");
  plot->add_option("--timeout", args->timeout, "Seconds to wait for the device before giving up")
    ->capture_default_str()
    ->check(finiteNumber(0, kMaxTimeoutSeconds, true));
  plot->callback([args] { runPlot(*args); });
}

}  // namespace shadelab
