#include "plot/plot_figure.h"

#include <plplot/plplot.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "brdf/angles.h"
#include "error.h"
#include "image/atomic_file.h"
#include "image/exr.h"

namespace shadelab {

namespace {

// Colour map 0: background, foreground, grid, then the series (Okabe and Ito's palette, which
// stays distinct for colour-blind readers); the last entry is set per polygon (lobe3d).
constexpr int kBackground = 0, kInk = 1, kGrid = 2, kFirstSeries = 3, kScratch = 15;
constexpr uint8_t kSeriesColours[][3] = {{0, 114, 178},   {213, 94, 0},   {0, 158, 115}, {204, 121, 167},
                                         {230, 159, 0},   {86, 180, 233}, {0, 0, 0},     {240, 228, 66},
                                         {120, 120, 120}, {160, 60, 160}, {90, 60, 30},  {0, 80, 80}};
constexpr int kSeriesColourCount = int(std::size(kSeriesColours));
// A log plot shows this many decades below its largest value (the slice more: its grazing rows
// reach far above the rest).
constexpr double kLogDecades = 4.0, kSliceLogDecades = 6.0;

// Text at PLplot's default size fits a figure of about 500 pixels; smaller figures (per panel)
// get smaller text, so labels keep to their margins.
double gTextScale = 1.0;

int seriesColour(size_t i) { return kFirstSeries + int(i % kSeriesColourCount); }

std::string format(const char* fmt, double v)
{
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

// What is plotted, in PLplot's text escapes; with `log`, as "log10 ..." (an axis whose labels are
// powers of ten says it already: pass false there).
std::string quantityText(const PlotOptions& o, bool log)
{
  const bool cos = o.quantity == PlotQuantity::FrCos && o.kind != PlotKind::Slice && o.kind != PlotKind::Albedo;
  std::string s = o.kind == PlotKind::Albedo ? "directional albedo" : cos ? "f#dr#u cos θ#do#u" : "f#dr#u";
  if (o.channel != PlotChannel::Lum) s += " (" + std::string(toString(o.channel)) + ")";
  return log ? "log#d10#u " + s : s;
}

std::string quantityText(const PlotOptions& o) { return quantityText(o, o.log); }

// The plotted value on the figure's axis: log10 where --log (NaN where not positive).
double axisValue(double v, bool log) { return log ? (v > 0.0 ? std::log10(v) : NAN) : v; }

// The largest finite axis value of every series, and the smallest (linear: at most 0).
void valueRange(const PlotData& d, double& lo, double& hi)
{
  lo = INFINITY, hi = -INFINITY;
  for (const PlotSeries& s : d.series)
    for (const PlotPoint& p : s.points) {
      const double v = axisValue(p.value, d.options.log);
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  if (!std::isfinite(hi)) lo = 0.0, hi = 1.0;
  if (d.options.log) {
    hi = std::ceil(hi + 1e-9);
    lo = std::max(std::floor(lo), hi - (d.options.kind == PlotKind::Slice ? kSliceLogDecades : kLogDecades));
  } else {
    lo = std::min(lo, 0.0);
    hi = hi > lo ? hi * 1.05 : lo + 1.0;
  }
  if (hi <= lo) hi = lo + 1.0;
}

// A radius for the polar and 3D plots: the value, or its decades above (top - kLogDecades).
double radiusOf(double v, bool log, double top)
{
  if (!log) return std::isfinite(v) ? std::max(v, 0.0) : NAN;
  const double a = axisValue(v, true);
  return std::isfinite(a) ? std::max(a - (top - kLogDecades), 0.0) : (std::isnan(v) ? NAN : 0.0);
}

// A round step giving about `count` intervals over `range`.
double niceStep(double range, int count)
{
  const double raw = range / count, p = std::pow(10.0, std::floor(std::log10(raw))), m = raw / p;
  return p * (m < 1.5 ? 1.0 : m < 3.0 ? 2.0 : m < 7.0 ? 5.0 : 10.0);
}

// Polylines of the finite runs of (x[i], y[i]).
void drawRuns(const std::vector<double>& x, const std::vector<double>& y)
{
  for (size_t i = 0; i < x.size();) {
    while (i < x.size() && !(std::isfinite(x[i]) && std::isfinite(y[i])))
      ++i;
    size_t j = i;
    while (j < x.size() && std::isfinite(x[j]) && std::isfinite(y[j]))
      ++j;
    if (j - i >= 2) plline(PLINT(j - i), x.data() + i, y.data() + i);
    if (j - i == 1) plpoin(1, x.data() + i, y.data() + i, 1);
    i = j;
  }
}

// Columns of the legend under a plot: three short labels to a row, fewer long ones.
PLINT legendColumns(const PlotData& d)
{
  size_t longest = 0;
  for (const PlotSeries& s : d.series)
    longest = std::max(longest, s.label.size());
  const size_t fit = longest <= 16 ? 3 : longest <= 30 ? 2 : 1;
  return PLINT(std::min(d.series.size(), fit));
}

// Inside the top right corner (the polar plot's is empty), or in rows under the axis label (the
// curves fill their corners).
void drawLegend(const PlotData& d, bool below = false)
{
  const size_t n = d.series.size();
  std::vector<PLINT> opts(n, PL_LEGEND_LINE), colours(n), styles(n), textColours(n, kInk);
  std::vector<PLFLT> widths(n, 2.0);
  std::vector<const char*> texts(n);
  for (size_t i = 0; i < n; ++i) {
    colours[i] = seriesColour(i);
    styles[i] = PLINT(1 + i % 8);
    texts[i] = d.series[i].label.c_str();
  }
  PLFLT w = 0.0, h = 0.0;
  const PLINT position =
    below ? PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE : PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE;
  const PLINT columns = below ? legendColumns(d) : 0, rows = below ? PLINT((n + size_t(columns) - 1) / size_t(columns)) : 0;
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, position, below ? 0.0 : 0.02, below ? 0.2 : 0.02, 0.08,
           kBackground, kInk, 1, rows, columns, PLINT(n), opts.data(), 1.0, 0.8, 2.0, 0.0, textColours.data(), texts.data(),
           nullptr, nullptr, nullptr, nullptr, colours.data(), styles.data(), widths.data(), nullptr, nullptr, nullptr, nullptr);
}

void seriesPen(size_t i)
{
  plcol0(seriesColour(i));
  pllsty(PLINT(1 + i % 8));
  plwidth(2.0);
}

// PLplot's eight styles are all dashes; the light's direction is dotted.
void dottedPen()
{
  const PLINT mark = 300, space = 1500;
  plstyl(1, &mark, &space);
}

void resetPen()
{
  plcol0(kInk);
  pllsty(1);
  plwidth(1.0);
}

std::string incidentText(const PlotOptions& o)
{
  return "θ#di#u = " + format("%g", o.thetaIn) + "°" + (o.phiIn != 0.0 ? ", φ#di#u = " + format("%g", o.phiIn) + "°" : "");
}

void drawCurves(const PlotData& d)
{
  const bool albedo = d.options.kind == PlotKind::Albedo;
  const double x0 = albedo ? 0.0 : -90.0, x1 = 90.0;
  double lo = 0.0, hi = 1.0;
  valueRange(d, lo, hi);
  if (albedo && !d.options.log) hi = std::max(hi, 1.0);
  pladv(0);
  plvsta();
  PLFLT vx0 = 0.0, vx1 = 1.0, vy0 = 0.0, vy1 = 1.0;
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  const size_t legendRows = (d.series.size() + size_t(legendColumns(d)) - 1) / size_t(legendColumns(d));
  plvpor(vx0, vx1, vy0 + 0.1 + 0.05 * double(legendRows), vy1);  // room for the legend
  plwind(x0, x1, lo, hi);
  plcol0(kGrid);
  plbox("g", 15.0, 0, d.options.log ? "gl" : "g", 0.0, 0);
  resetPen();
  plbox("bcnst", 15.0, 3, d.options.log ? "bcnstvl" : "bcnstv", 0.0, 0);
  const std::string title =
    albedo ? "Directional albedo" : quantityText(d.options) + " in the incidence plane, " + incidentText(d.options);
  pllab(albedo ? "θ#di#u (degrees)" : "θ#do#u (degrees; negative: the side of L)", quantityText(d.options, false).c_str(),
        title.c_str());
  if (!albedo) {
    // The mirror direction, and the light's.
    const double t = d.options.thetaIn;
    plcol0(kInk);
    pllsty(2);
    pljoin(t, lo, t, hi);
    dottedPen();
    pljoin(-t, lo, -t, hi);
    pllsty(1);
    plschr(0.0, 0.8 * gTextScale);
    plptex(t, lo + 0.96 * (hi - lo), 1.0, 0.0, -0.05, "mirror");
    plptex(-t, lo + 0.96 * (hi - lo), 1.0, 0.0, 1.05, "L");
    plschr(0.0, gTextScale);
  }
  for (size_t i = 0; i < d.series.size(); ++i) {
    std::vector<double> x, y;
    for (const PlotPoint& p : d.series[i].points) {
      x.push_back(p.x);
      y.push_back(std::max(axisValue(p.value, d.options.log), lo));
    }
    seriesPen(i);
    drawRuns(x, y);
  }
  resetPen();
  drawLegend(d, true);
}

// The axis labels of the polar plot: distances from the origin are not signed.
void absoluteLabel(PLINT, PLFLT value, char* label, PLINT length, PLPointer)
{
  std::snprintf(label, size_t(length), "%g", std::abs(value) < 1e-12 ? 0.0 : std::abs(value));
}

void drawPolar(const PlotData& d)
{
  double lo = 0.0, top = 1.0;
  valueRange(d, lo, top);
  double R = 0.0;
  for (const PlotSeries& s : d.series)
    for (const PlotPoint& p : s.points)
      if (const double r = radiusOf(p.value, d.options.log, top); std::isfinite(r)) R = std::max(R, r);
  R = R > 0.0 ? R * 1.08 : 1.0;
  plenv(-R, R, 0.0, R * 1.04, 1, -2);
  // Rings at round radii, spokes every 15 degrees, labelled every 30.
  const double step = niceStep(R, 4);
  plcol0(kGrid);
  for (double r = step; r < R * 1.0001; r += step)
    plarc(0.0, 0.0, r, r, 0.0, 180.0, 0.0, 0);
  plschr(0.0, 0.8 * gTextScale);
  for (int a = -90; a <= 90; a += 15) {
    const double t = glm::radians(double(a));
    plcol0(kGrid);
    pljoin(0.0, 0.0, R * std::sin(t), R * std::cos(t));
    if (a % 30 == 0 && std::abs(a) != 90) {
      plcol0(kInk);
      plptex(1.03 * R * std::sin(t), 1.01 * R * std::cos(t), std::cos(t), -std::sin(t), 0.5, (format("%g", a) + "°").c_str());
    }
  }
  plschr(0.0, gTextScale);
  resetPen();
  plslabelfunc(absoluteLabel, nullptr);
  plbox("bnost", step, 2, "", 0.0, 0);
  plslabelfunc(nullptr, nullptr);
  std::string xLabel = quantityText(d.options);
  if (d.options.log) xLabel += " + " + format("%g", kLogDecades - top) + " (radius)";
  pllab(xLabel.c_str(), "", (quantityText(d.options) + ", incidence plane, " + incidentText(d.options)).c_str());
  const double ti = glm::radians(d.options.thetaIn);
  pllsty(2);
  pljoin(0.0, 0.0, R * std::sin(ti), R * std::cos(ti));
  dottedPen();
  pljoin(0.0, 0.0, -R * std::sin(ti), R * std::cos(ti));
  pllsty(1);
  plschr(0.0, 0.8 * gTextScale);
  plptex(0.7 * R * std::sin(ti) + 0.03 * R, 0.7 * R * std::cos(ti), 1.0, 0.0, 0.0, "mirror");
  plptex(-0.7 * R * std::sin(ti), 0.7 * R * std::cos(ti), 1.0, 0.0, 1.3, "L");
  plschr(0.0, gTextScale);
  for (size_t i = 0; i < d.series.size(); ++i) {
    std::vector<double> x, y;
    for (const PlotPoint& p : d.series[i].points) {
      const double r = radiusOf(p.value, d.options.log, top), t = glm::radians(p.x);
      x.push_back(r * std::sin(t));
      y.push_back(r * std::cos(t));
    }
    seriesPen(i);
    drawRuns(x, y);
  }
  resetPen();
  drawLegend(d);
}

// One panel per model, all at the same scale: interpenetrating opaque lobes hide each other.
void drawLobes(const PlotData& d)
{
  double lo = 0.0, top = 1.0;
  valueRange(d, lo, top);
  struct Quad {
    double x[4], y[4], z[4];
    double depth;
    glm::dvec3 colour;
  };
  // Seen from altitude 30 degrees, azimuth 35 (plw3d's convention); painted far to near.
  const double alt = glm::radians(30.0), az = glm::radians(35.0);
  const glm::dvec3 toViewer(-std::cos(alt) * std::sin(az), -std::cos(alt) * std::cos(az), std::sin(alt));
  const glm::dvec3 toLight = glm::normalize(toViewer + glm::dvec3(-0.4, 0.0, 0.6));
  std::vector<std::vector<glm::dvec3>> points;
  double extent = 0.0;
  for (const PlotSeries& series : d.series) {
    std::vector<glm::dvec3>& p = points.emplace_back(series.points.size());
    for (size_t i = 0; i < p.size(); ++i) {
      const PlotPoint& q = series.points[i];
      const double r = radiusOf(q.value, d.options.log, top);
      p[i] = glm::dvec3(directionFromDegrees(q.thetaOut, q.phiOut)) * r;
      if (std::isfinite(r)) extent = std::max({extent, std::abs(p[i].x), std::abs(p[i].y), p[i].z});
    }
  }
  extent = extent > 0.0 ? extent * 1.05 : 1.0;
  const glm::dvec3 L(directionFromDegrees(d.options.thetaIn, d.options.phiIn));
  for (size_t s = 0; s < d.series.size(); ++s) {
    const std::vector<glm::dvec3>& p = points[s];
    const uint8_t* c = kSeriesColours[s % kSeriesColourCount];
    std::vector<Quad> quads;
    for (uint32_t r = 0; r + 1 < d.rows; ++r)
      for (uint32_t col = 0; col + 1 < d.columns; ++col) {
        const size_t k[4] = {r * d.columns + col, r * d.columns + col + 1, (r + 1) * d.columns + col + 1,
                             (r + 1) * d.columns + col};
        Quad q{};
        glm::dvec3 centre(0.0);
        bool finite = true;
        for (int v = 0; v < 4; ++v) {
          finite = finite && std::isfinite(p[k[v]].x);
          q.x[v] = p[k[v]].x, q.y[v] = p[k[v]].y, q.z[v] = p[k[v]].z;
          centre += p[k[v]] / 4.0;
        }
        if (!finite) continue;
        const glm::dvec3 n = glm::cross(p[k[2]] - p[k[0]], p[k[3]] - p[k[1]]);
        const double len = glm::length(n);
        const double shade = len > 0.0 ? 0.3 + 0.7 * std::abs(glm::dot(n / len, toLight)) : 0.6;
        q.depth = glm::dot(centre, toViewer);
        q.colour = glm::dvec3(c[0], c[1], c[2]) * shade + glm::dvec3(255.0) * (1.0 - shade) * 0.25;
        quads.push_back(q);
      }
    std::sort(quads.begin(), quads.end(), [](const Quad& a, const Quad& b) { return a.depth < b.depth; });
    pladv(int(s) + 1);
    plvpor(0.0, 1.0, 0.0, 0.84);
    plwind(-0.85, 0.85, -0.6, 0.95);
    plw3d(1.0, 1.0, 0.5, -extent, extent, -extent, extent, 0.0, extent, glm::degrees(alt), glm::degrees(az));
    resetPen();
    const double tick = niceStep(extent, 2);  // few labels: the slanted axes are short
    plbox3("bnstu", "x", tick, 0, "bnstu", "y", tick, 0, "bcdmnstuv", "z", tick, 0);
    // The mirror direction (dashed) and the light's (dotted), drawn first: the lobe hides what is behind it.
    const double mx[2] = {0.0, -L.x * extent}, my[2] = {0.0, -L.y * extent}, mz[2] = {0.0, L.z * extent};
    const double lx[2] = {0.0, L.x * extent}, ly[2] = {0.0, L.y * extent}, lz[2] = {0.0, L.z * extent};
    plwidth(2.0);
    pllsty(2);
    plline3(2, mx, my, mz);
    dottedPen();
    plline3(2, lx, ly, lz);
    resetPen();
    for (const Quad& q : quads) {
      plscol0(kScratch, int(std::clamp(q.colour.r, 0.0, 255.0)), int(std::clamp(q.colour.g, 0.0, 255.0)),
              int(std::clamp(q.colour.b, 0.0, 255.0)));
      plcol0(kScratch);
      plfill3(4, q.x, q.y, q.z);
    }
    resetPen();
    plmtex("t", 3.2, 0.5, 0.5, d.series[s].label.c_str());
    plschr(0.0, 0.75 * gTextScale);
    plmtex("t", 2.6, 0.5, 0.5, ("radius: " + quantityText(d.options) + ", " + incidentText(d.options)).c_str());
    plmtex("t", 1.2, 0.5, 0.5, "dashed: mirror direction, dotted: L");
    plschr(0.0, gTextScale);
  }
}

void setViridis()
{
  // Control points of matplotlib's viridis: perceptually uniform and readable in grey.
  const PLFLT pos[] = {0.0, 0.25, 0.5, 0.75, 1.0};
  const PLFLT r[] = {68 / 255.0, 59 / 255.0, 33 / 255.0, 94 / 255.0, 253 / 255.0};
  const PLFLT g[] = {1 / 255.0, 82 / 255.0, 145 / 255.0, 201 / 255.0, 231 / 255.0};
  const PLFLT b[] = {84 / 255.0, 139 / 255.0, 140 / 255.0, 98 / 255.0, 37 / 255.0};
  plscmap1n(256);
  plscmap1l(1, 5, pos, r, g, b, nullptr);
}

void drawSlices(const PlotData& d, uint32_t panelWidth, uint32_t pageHeight)
{
  // The colour range ends at the 99th percentile: f_r grows without bound towards grazing theta_d
  // for many models, and one row of such cells would leave the rest of the slice one colour. What
  // lies above is drawn in the top colour, and the colour bar gets a cap to say so.
  std::vector<double> finite;
  for (const PlotSeries& series : d.series)
    for (const PlotPoint& p : series.points)
      if (const double v = axisValue(p.value, d.options.log); std::isfinite(v)) finite.push_back(v);
  double lo = 0.0, hi = 1.0, top = hi;
  if (!finite.empty()) {
    std::sort(finite.begin(), finite.end());
    top = finite.back();
    hi = finite[size_t(0.99 * double(finite.size() - 1))];
    lo = finite.front();
    if (d.options.log) {
      hi = std::ceil(hi + 1e-9);
      lo = std::max(std::floor(lo), hi - kSliceLogDecades);
    } else {
      lo = std::min(lo, 0.0);
    }
  }
  if (hi <= lo) hi = lo + 1.0;
  // Panels side by side on one page (plcolorbar misplaces its bar on PLplot's later subpages), at
  // margins in pixels scaled with the text, the colour bar right of the last.
  const double n = double(d.series.size()), pageW = n * panelWidth, k = gTextScale;
  const double barW = 95.0 * k / pageW, panelW = (1.0 - barW) / n;
  const double left = 62.0 * k / pageW, right = 14.0 * k / pageW;
  const double y0 = 60.0 * k / pageHeight, y1 = 1.0 - 34.0 * k / pageHeight;
  const double tick = panelW * pageW < 260.0 ? 30.0 : 15.0;  // labels every 15 degrees run together in a narrow panel
  pladv(0);
  for (size_t s = 0; s < d.series.size(); ++s) {
    const double x0 = double(s) * panelW + left, x1 = double(s + 1) * panelW - right;
    plvpor(x0, std::max(x1, x0 + 0.01), std::min(y0, 0.45), std::max(y1, 0.55));
    plwind(0.0, 90.0, 0.0, 90.0);
    // plimage indexes [x][y]; a value below the range is not drawn: non-finite cells stay background.
    std::vector<std::vector<double>> columns(d.columns, std::vector<double>(d.rows));
    std::vector<const double*> ptrs(d.columns);
    for (uint32_t c = 0; c < d.columns; ++c) {
      for (uint32_t r = 0; r < d.rows; ++r) {
        const double v = axisValue(d.series[s].points[r * d.columns + c].value, d.options.log);
        columns[c][r] = std::isnan(v) ? lo - 1e30 : std::clamp(v, lo, hi);
      }
      ptrs[c] = columns[c].data();
    }
    // Colours from the shared range, not from each panel's own (plimage's) minimum and maximum.
    plimagefr(ptrs.data(), PLINT(d.columns), PLINT(d.rows), 0.0, 90.0, 0.0, 90.0, lo, hi, lo, hi, nullptr, nullptr);
    resetPen();
    plbox("bcnst", tick, 3, "bcnstv", tick, 3);
    pllab("θ#dh#u (degrees)", "θ#dd#u (degrees)", d.series[s].label.c_str());
  }
  // One colour bar for the panels, which share its range: drawn last, as plcolorbar leaves
  // plimage's state changed for later panels.
  const char* axisOpts[] = {"bcvtm"};
  const std::string label = quantityText(d.options);
  const char* labels[] = {label.c_str()};
  const PLINT labelOpts[] = {PL_COLORBAR_LABEL_RIGHT};
  const PLFLT ticks[] = {0.0};
  const PLINT subTicks[] = {0};
  const PLINT nValues[] = {2};
  const PLFLT range[] = {lo, hi};
  const PLFLT* values[] = {range};
  PLFLT w = 0.0, h = 0.0;
  const PLINT cap = top > hi ? PL_COLORBAR_CAP_HIGH : PL_COLORBAR_CAP_NONE;
  plcolorbar(&w, &h, PL_COLORBAR_IMAGE | cap, PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.03, 0.0, 0.04,
             1.0, kBackground, kInk, 1, 0.0, 1.0, 0, 0.0, 1, labelOpts, labels, 1, axisOpts, ticks, subTicks, nValues, values);
}

// PLplot reports failures through these: an abort (a call that did nothing) is kept and thrown
// after plend; an exit cannot be returned from, so it says what failed and ends the process.
std::string gPlplotAbort;
std::filesystem::path gPlplotTemp;

void onPlplotAbort(const char* message)
{
  if (gPlplotAbort.empty()) gPlplotAbort = message;
}

int onPlplotExit(const char* message)
{
  std::fprintf(stderr, "shadelab: PLplot failed: %s\n", message);
  if (!gPlplotTemp.empty()) unlink(gPlplotTemp.c_str());
  return 1;
}

std::string extensionOf(const std::filesystem::path& out)
{
  std::string e = out.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e.empty() ? e : e.substr(1);
}

// PLplot writes a named file: a private temporary one, copied to the target atomically after.
class TempFile {
public:
  explicit TempFile(const std::string& extension)
  {
    std::string pattern = (std::filesystem::temp_directory_path() / "shadelab-plot-XXXXXX").string() + "." + extension;
    const int fd = mkstemps(pattern.data(), int(extension.size() + 1));
    if (fd < 0) throw Error("cannot create a temporary file for the plot in " + std::filesystem::temp_directory_path().string());
    close(fd);
    path_ = pattern;
  }
  ~TempFile() { unlink(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::filesystem::path& path() const { return path_; }

private:
  std::filesystem::path path_;
};

// Whether PLplot has the driver: without it, plinit would ask on the terminal for another one.
bool hasDriver(const std::string& name)
{
  int count = 128;
  std::vector<const char*> menu(static_cast<size_t>(count)), names(static_cast<size_t>(count));
  const char** menuPtr = menu.data();
  const char** namesPtr = names.data();
  plgFileDevs(&menuPtr, &namesPtr, &count);
  for (int i = 0; i < count; ++i)
    if (namesPtr[i] && name == namesPtr[i]) return true;
  return false;
}

}  // namespace

bool isFigureFormat(const std::filesystem::path& out)
{
  const std::string e = extensionOf(out);
  return e == "png" || e == "svg" || e == "pdf";
}

void drawPlot(const PlotData& d, const std::filesystem::path& out, uint32_t width, uint32_t height)
{
  const std::string ext = extensionOf(out);
  if (!isFigureFormat(out)) throw UsageError(out.string() + ": a plot is written as .png, .svg or .pdf");
  const std::string driver = ext + "cairo";
  if (!hasDriver(driver))
    throw Error(out.string() + ": PLplot has no " + driver + " driver (Debian: install plplot-driver-cairo; tools/setup does)");
  TempFile temp(ext);
  gPlplotTemp = temp.path();
  gPlplotAbort.clear();
  plsexit(onPlplotExit);
  plsabort(onPlplotAbort);
  // Where PLplot reports an aborted call (instead of printing it): the first one is kept above.
  static PLINT errorCode = 0;
  static char errorText[320];
  plsError(&errorCode, errorText);
  plsdev(driver.c_str());
  plsfnam(temp.path().c_str());
  const bool panelled = d.options.kind == PlotKind::Slice || d.options.kind == PlotKind::Lobe3d;
  const size_t panels = panelled ? d.series.size() : 1;
  const size_t subpages = d.options.kind == PlotKind::Lobe3d ? panels : 1;
  plspage(0.0, 0.0, PLINT(width * panels), PLINT(height), 0, 0);
  plscmap0n(16);
  plscol0(kBackground, 255, 255, 255);
  plscol0(kInk, 0, 0, 0);
  plscol0(kGrid, 205, 205, 205);
  for (int i = 0; i < kSeriesColourCount && kFirstSeries + i < kScratch; ++i)
    plscol0(kFirstSeries + i, kSeriesColours[i][0], kSeriesColours[i][1], kSeriesColours[i][2]);
  setViridis();
  plssub(PLINT(subpages), 1);
  plinit();
  gTextScale = std::clamp(std::min(double(width), double(height)) / 480.0, 0.45, 1.0);
  plschr(0.0, gTextScale);
  // Plain numbers on the axes, not a "(x10^-1)" multiplier beside them.
  plsxax(6, 0);
  plsyax(6, 0);
  plszax(6, 0);
  switch (d.options.kind) {
    case PlotKind::Polar: drawPolar(d); break;
    case PlotKind::Cartesian:
    case PlotKind::Albedo: drawCurves(d); break;
    case PlotKind::Lobe3d: drawLobes(d); break;
    case PlotKind::Slice: drawSlices(d, width, height); break;
  }
  plend();
  gPlplotTemp.clear();
  if (!gPlplotAbort.empty()) throw Error(out.string() + ": PLplot could not draw the plot: " + gPlplotAbort);
  std::ifstream in(temp.path(), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw Error(out.string() + ": cannot read back the plot PLplot wrote");
  if (bytes.empty()) throw Error(out.string() + ": PLplot wrote an empty file");
  writeFileAtomically(out, bytes);
}

void writeSliceExr(const PlotData& d, const std::filesystem::path& out)
{
  std::vector<std::vector<float>> pixels(d.series.size(), std::vector<float>(size_t(d.columns) * d.rows * 4, 0.0f));
  std::vector<ExrLayer> layers;
  for (size_t s = 0; s < d.series.size(); ++s) {
    for (uint32_t r = 0; r < d.rows; ++r)
      for (uint32_t c = 0; c < d.columns; ++c) {
        const glm::vec3 f = d.series[s].points[r * d.columns + c].rgb;
        const bool finite = std::isfinite(f.r) && std::isfinite(f.g) && std::isfinite(f.b);
        float* px = &pixels[s][((d.rows - 1 - r) * size_t(d.columns) + c) * 4];
        px[0] = finite ? f.r : 0.0f, px[1] = finite ? f.g : 0.0f, px[2] = finite ? f.b : 0.0f, px[3] = 1.0f;
      }
    std::string name;
    if (s > 0) {
      name = std::to_string(s + 1) + "_" + d.series[s].label;
      std::replace(name.begin(), name.end(), '.', '_');
    }
    layers.push_back({.name = name, .width = d.columns, .height = d.rows, .rgba = pixels[s].data()});
  }
  ExrAttributes attributes{{"plotKind", std::string("slice")},
                           {"phiD", 90.0},
                           {"axes", std::string("x: theta_h 0..90 degrees, y (upwards): theta_d 0..90, cell centres")}};
  for (size_t s = 0; s < d.series.size(); ++s)
    attributes["model" + std::to_string(s + 1)] = d.series[s].label;
  writeExr(out, layers, ExrPixelType::Float, attributes);
}

}  // namespace shadelab
