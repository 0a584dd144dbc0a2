#include "plot/plot_data.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "brdf/angles.h"
#include "image/atomic_file.h"
#include "render/brdf_eval.h"

namespace shadelab {

std::string_view toString(PlotKind kind)
{
  switch (kind) {
    case PlotKind::Polar: return "polar";
    case PlotKind::Cartesian: return "cartesian";
    case PlotKind::Lobe3d: return "lobe3d";
    case PlotKind::Slice: return "slice";
    case PlotKind::Albedo: return "albedo";
  }
  return "?";
}

std::string_view toString(PlotChannel channel)
{
  switch (channel) {
    case PlotChannel::R: return "r";
    case PlotChannel::G: return "g";
    case PlotChannel::B: return "b";
    case PlotChannel::Lum: return "lum";
  }
  return "?";
}

std::string_view toString(PlotQuantity quantity) { return quantity == PlotQuantity::Fr ? "fr" : "fr-cos"; }

double channelValue(glm::vec3 rgb, PlotChannel channel)
{
  switch (channel) {
    case PlotChannel::R: return rgb.r;
    case PlotChannel::G: return rgb.g;
    case PlotChannel::B: return rgb.b;
    case PlotChannel::Lum: return 0.2126 * rgb.r + 0.7152 * rgb.g + 0.0722 * rgb.b;
  }
  return 0.0;
}

namespace {

double degrees(double radians) { return radians * 180.0 / M_PI; }

// phi in [0, 360), as brdf eval's azimuths.
double wrapDegrees(double phi)
{
  phi = std::fmod(phi, 360.0);
  return phi < 0.0 ? phi + 360.0 : phi;
}

// theta and phi of a unit vector given in double, in degrees.
void anglesOf(glm::dvec3 d, double& theta, double& phi)
{
  theta = degrees(std::acos(std::clamp(d.z, -1.0, 1.0)));
  phi = wrapDegrees(degrees(std::atan2(d.y, d.x)));
}

// The points a kind evaluates, without values; `columns`/`rows` set for the grids.
std::vector<PlotPoint> layout(const PlotOptions& o, uint32_t& columns, uint32_t& rows)
{
  std::vector<PlotPoint> points;
  rows = 1;
  switch (o.kind) {
    case PlotKind::Polar:
    case PlotKind::Cartesian:
      // The incidence plane: negative angles on the side of L, positive on the mirror side.
      columns = 721;
      for (uint32_t i = 0; i < columns; ++i) {
        const double s = -90.0 + 0.25 * i;
        points.push_back({.thetaIn = o.thetaIn,
                          .phiIn = o.phiIn,
                          .thetaOut = std::abs(s),
                          .phiOut = wrapDegrees(s >= 0.0 ? o.phiIn + 180.0 : o.phiIn),
                          .x = s});
      }
      break;
    case PlotKind::Lobe3d:
      columns = 61;  // phi_out 0, 6, ..., 360 (the seam repeated, so the surface closes)
      rows = 31;     // theta_out 0, 3, ..., 90
      for (uint32_t r = 0; r < rows; ++r)
        for (uint32_t c = 0; c < columns; ++c)
          points.push_back(
            {.thetaIn = o.thetaIn, .phiIn = o.phiIn, .thetaOut = 3.0 * r, .phiOut = 6.0 * c, .x = 6.0 * c, .y = 3.0 * r});
      break;
    case PlotKind::Slice: {
      columns = rows = 180;
      const double phiD = M_PI / 2.0;
      for (uint32_t r = 0; r < rows; ++r)
        for (uint32_t c = 0; c < columns; ++c) {
          const double th = (c + 0.5) * 0.5, td = (r + 0.5) * 0.5;
          const double h = glm::radians(th), d = glm::radians(td);
          // The difference vector about H = (sin th, 0, cos th): rotated by th about y.
          const glm::dvec3 D(std::sin(d) * std::cos(phiD), std::sin(d) * std::sin(phiD), std::cos(d));
          auto rotate = [&](glm::dvec3 v) {
            return glm::dvec3(v.x * std::cos(h) + v.z * std::sin(h), v.y, -v.x * std::sin(h) + v.z * std::cos(h));
          };
          PlotPoint p{.x = th, .y = td};
          anglesOf(rotate(D), p.thetaIn, p.phiIn);
          anglesOf(rotate(glm::dvec3(-D.x, -D.y, D.z)), p.thetaOut, p.phiOut);
          points.push_back(p);
        }
      break;
    }
    case PlotKind::Albedo:
      columns = 37;
      for (uint32_t i = 0; i < columns; ++i)
        points.push_back({.thetaIn = 2.5 * i, .phiIn = o.phiIn, .x = 2.5 * i});
      break;
  }
  return points;
}

}  // namespace

PlotData samplePlot(const Context& ctx, const std::vector<PlotModel>& models, const PlotOptions& options)
{
  PlotData data{.options = options};
  for (const PlotModel& m : models) {
    PlotSeries series{.label = m.label, .points = layout(options, data.columns, data.rows)};
    BrdfEvaluator eval(ctx, m.model);
    std::vector<glm::vec3> f;
    if (options.kind == PlotKind::Albedo) {
      std::vector<AlbedoQuery> queries;
      for (const PlotPoint& p : series.points)
        queries.push_back({.V = directionFromDegrees(p.thetaIn, p.phiIn)});
      // 4 replicas of a 128 x 128 lattice: standard errors near 1e-3 for the built-in models.
      for (const AlbedoResult& r : eval.albedo(queries, {m.values}, {.resolution = 128, .replicas = 4}))
        f.push_back(glm::vec3(r.mean));
    } else {
      std::vector<BrdfSample> samples;
      for (const PlotPoint& p : series.points)
        samples.push_back({.L = directionFromDegrees(p.thetaIn, p.phiIn), .V = directionFromDegrees(p.thetaOut, p.phiOut)});
      f = eval.evaluate(samples, {m.values});
    }
    for (size_t i = 0; i < f.size(); ++i) {
      PlotPoint& p = series.points[i];
      p.rgb = f[i];
      if (!std::isfinite(f[i].r) || !std::isfinite(f[i].g) || !std::isfinite(f[i].b)) {
        p.value = NAN;
        ++series.nonFinite;
        continue;
      }
      p.value = channelValue(f[i], options.channel);
      const bool curve = options.kind == PlotKind::Polar || options.kind == PlotKind::Cartesian;
      if (options.quantity == PlotQuantity::FrCos && (curve || options.kind == PlotKind::Lobe3d))
        p.value *= double(directionFromDegrees(p.thetaOut, p.phiOut).z);
    }
    data.series.push_back(std::move(series));
  }
  return data;
}

std::string nonFiniteRanges(const PlotData& data, const PlotSeries& series)
{
  if (series.nonFinite == 0) return {};
  const PlotKind kind = data.options.kind;
  const char* xName = kind == PlotKind::Lobe3d   ? "phi_out"
                      : kind == PlotKind::Slice  ? "theta_h"
                      : kind == PlotKind::Albedo ? "theta_in"
                                                 : "theta_out";
  const char* yName = kind == PlotKind::Lobe3d ? "theta_out" : "theta_d";
  char buf[96];
  std::string s;
  if (data.rows == 1) {
    // Runs of consecutive non-finite samples.
    const auto& p = series.points;
    for (size_t i = 0; i < p.size(); ++i) {
      if (!std::isnan(p[i].value)) continue;
      size_t j = i;
      while (j + 1 < p.size() && std::isnan(p[j + 1].value))
        ++j;
      std::snprintf(buf, sizeof(buf), i == j ? "%g" : "%g to %g", p[i].x, p[j].x);
      s += (s.empty() ? std::string(xName) + " " : std::string(", ")) + buf;
      i = j;
    }
    return s + " degrees";
  }
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const PlotPoint& p : series.points)
    if (std::isnan(p.value)) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
  std::snprintf(buf, sizeof(buf), "%s %g to %g and %s %g to %g degrees", yName, y0, y1, xName, x0, x1);
  return buf;
}

void writePlotCsv(const std::filesystem::path& path, const PlotData& data)
{
  std::string s = "model,theta_in,phi_in,theta_out,phi_out,x,y,r,g,b,value\n";
  char buf[320];
  for (const PlotSeries& series : data.series)
    for (const PlotPoint& p : series.points) {
      // Angles to 17 digits: brdf eval given them evaluates at the same float directions.
      std::snprintf(buf, sizeof(buf), ",%.17g,%.17g,%.17g,%.17g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", p.thetaIn, p.phiIn, p.thetaOut,
                    p.phiOut, p.x, p.y, double(p.rgb.r), double(p.rgb.g), double(p.rgb.b), p.value);
      // A label with a comma or quote is quoted (RFC 4180).
      std::string label = series.label;
      if (label.find_first_of(",\"") != std::string::npos) {
        std::string q = "\"";
        for (char c : label)
          q += c == '"' ? std::string("\"\"") : std::string(1, c);
        label = q + "\"";
      }
      s += label + buf;
    }
  writeFileAtomically(path, s);
}

}  // namespace shadelab
