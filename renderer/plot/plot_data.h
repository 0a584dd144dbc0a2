// What `shadelab brdf plot` shows, as numbers: each model evaluated on the device (BrdfEvaluator,
// the evaluator of `brdf eval`) at the directions a plot kind needs. Drawing (plot_figure.h) and the
// --csv file both read this, so the tests check the drawn data against `brdf eval` through it.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "brdf/model.h"

namespace shadelab {

class Context;

enum class PlotKind { Polar, Cartesian, Lobe3d, Slice, Albedo };
enum class PlotChannel { R, G, B, Lum };
// f_r, or f_r cos(theta) of the direction the plot varies (the outgoing one): Lambert's f_r cos is
// the circle through the origin of the textbooks' polar plots.
enum class PlotQuantity { Fr, FrCos };

std::string_view toString(PlotKind kind);
std::string_view toString(PlotChannel channel);
std::string_view toString(PlotQuantity quantity);

struct PlotModel {
  BrdfModel model;
  ParamValues values;
  std::string label;  // the legend's entry: the name, and the parameters set away from their defaults
};

struct PlotOptions {
  PlotKind kind = PlotKind::Polar;
  double thetaIn = 45.0, phiIn = 0.0;  // degrees: the fixed incident direction (polar, cartesian, lobe3d)
  PlotChannel channel = PlotChannel::Lum;
  PlotQuantity quantity = PlotQuantity::FrCos;
  bool log = false;
};

// One evaluation. The angles are those `brdf eval` takes for the same pair of directions (theta
// in [0, 90], phi in [0, 360)); `x`, `y` are where the plot puts it: the signed outgoing angle
// (polar, cartesian: positive on the mirror side), the outgoing theta and phi (lobe3d), theta_h
// and theta_d (slice), theta_in (albedo).
struct PlotPoint {
  double thetaIn = 0.0, phiIn = 0.0, thetaOut = 0.0, phiOut = 0.0;
  double x = 0.0, y = 0.0;
  glm::vec3 rgb{0.0f};  // f_r (albedo: the directional albedo)
  double value = 0.0;   // the plotted quantity of the chosen channel; NaN where rgb is not finite
};

struct PlotSeries {
  std::string label;
  std::vector<PlotPoint> points;
  size_t nonFinite = 0;
};

struct PlotData {
  PlotOptions options;
  std::vector<PlotSeries> series;
  // Points are in rows: `columns` points of increasing x per row, rows of increasing y (lobe3d,
  // slice); a single row for the curves.
  uint32_t columns = 0, rows = 1;
};

// Samples per kind (docs/plots.md): polar and cartesian every 0.25 degrees of the incidence plane;
// lobe3d every 3 degrees of theta_out by 6 of phi_out; the slice at 180 x 180 cell centres of
// theta_h, theta_d in [0, 90) with phi_d = 90 degrees (Burley 2012); albedo every 2.5 degrees of
// theta_in, by the evaluator's quadrature.
PlotData samplePlot(const Context& ctx, const std::vector<PlotModel>& models, const PlotOptions& options);

// The channel of one f_r value that a plot shows (luminance: Rec. 709 weights).
double channelValue(glm::vec3 rgb, PlotChannel channel);

// Where a series is not finite, as ranges of the plotted coordinates ("theta_out 87.5 to 90"),
// for the warning; empty when it is finite everywhere.
std::string nonFiniteRanges(const PlotData& data, const PlotSeries& series);

// The samples as CSV: model, the four angles, x, y, r, g, b, value.
void writePlotCsv(const std::filesystem::path& path, const PlotData& data);

}  // namespace shadelab
