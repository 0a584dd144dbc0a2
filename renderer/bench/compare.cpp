#include "bench/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace shadelab {

double noiseAllowance(double cvA, double cvB) { return std::max(0.02, 2.0 * std::sqrt(cvA * cvA + cvB * cvB)); }

namespace {
std::string join(const std::vector<std::string>& v)
{
  std::string s;
  for (const std::string& x : v)
    s += (s.empty() ? "" : ",") + x;
  return s;
}

void differs(std::vector<std::string>& out, const char* what, const std::string& a, const std::string& b)
{
  if (a != b) out.push_back(std::string(what) + ": " + a + " vs " + b);
}
}  // namespace

ReportComparison compareReports(const BenchReport& a, const BenchReport& b)
{
  ReportComparison r;
  const BenchSettings &sa = a.settings, &sb = b.settings;
  differs(r.settingsDifferences, "scene", sa.scene, sb.scene);
  differs(r.settingsDifferences, "size", std::to_string(sa.width) + "x" + std::to_string(sa.height),
          std::to_string(sb.width) + "x" + std::to_string(sb.height));
  differs(r.settingsDifferences, "brdfs", join(sa.brdfs), join(sb.brdfs));
  differs(r.settingsDifferences, "shadings", join(sa.shadings), join(sb.shadings));
  differs(r.settingsDifferences, "interpolations", join(sa.interpolations), join(sb.interpolations));
  differs(r.settingsDifferences, "tessellation", std::to_string(sa.tessellation), std::to_string(sb.tessellation));
  differs(r.settingsDifferences, "lights", std::to_string(sa.lights), std::to_string(sb.lights));
  differs(r.settingsDifferences, "colour format", sa.colorFormat, sb.colorFormat);
  differs(r.settingsDifferences, "math", sa.math, sb.math);
  differs(r.settingsDifferences, "renderer", sa.renderer, sb.renderer);
  differs(r.settingsDifferences, "spp", std::to_string(sa.spp), std::to_string(sb.spp));
  differs(r.settingsDifferences, "filter", sa.filter, sb.filter);
  differs(r.settingsDifferences, "max depth", std::to_string(sa.maxDepth), std::to_string(sb.maxDepth));
  differs(r.settingsDifferences, "time source", a.timeSource, b.timeSource);

  std::map<std::string, const BenchCaseResult*> inB;
  for (const BenchCaseResult& c : b.cases)
    inB[c.benchCase.key()] = &c;
  for (const BenchCaseResult& ca : a.cases) {
    const std::string key = ca.benchCase.key();
    const auto it = inB.find(key);
    if (it == inB.end()) {
      r.onlyInA.push_back(key);
      continue;
    }
    const BenchCaseResult& cb = *it->second;
    CaseComparison c;
    c.key = key;
    c.millisecondsA = ca.frameMilliseconds();
    c.millisecondsB = cb.frameMilliseconds();
    c.speedup = c.millisecondsB > 0.0 ? c.millisecondsA / c.millisecondsB : 0.0;
    c.noise = noiseAllowance(ca.frameCv(), cb.frameCv());
    c.significant = std::abs(c.speedup - 1.0) > c.noise;
    r.cases.push_back(c);
    inB.erase(it);
  }
  for (const BenchCaseResult& c : b.cases)
    if (inB.count(c.benchCase.key())) r.onlyInB.push_back(c.benchCase.key());
  r.scoreRatio = a.score > 0.0 ? b.score / a.score : 0.0;
  return r;
}

std::string formatComparison(const ReportComparison& c, const std::string& nameA, const std::string& nameB)
{
  std::string out;
  char line[1024];
  int width = 44;  // the case column fits the longest key
  for (const CaseComparison& k : c.cases)
    width = std::max(width, int(std::min<size_t>(k.key.size(), 200)));
  std::snprintf(line, sizeof line, "A = %s, B = %s\n", nameA.c_str(), nameB.c_str());
  out += line;
  std::snprintf(line, sizeof line, "%-*s %10s %10s %8s %7s  %s\n", width, "case", "A ms", "B ms", "A/B", "noise", "verdict");
  out += line;
  for (const CaseComparison& k : c.cases) {
    const char* verdict = !k.significant ? "same within noise" : k.speedup > 1.0 ? "B FASTER" : "B SLOWER";
    std::snprintf(line, sizeof line, "%-*s %10.3f %10.3f %8.3f %6.1f%%  %s\n", width, k.key.c_str(), k.millisecondsA,
                  k.millisecondsB, k.speedup, k.noise * 100.0, verdict);
    out += line;
  }
  for (const std::string& k : c.onlyInA)
    out += "only in A: " + k + "\n";
  for (const std::string& k : c.onlyInB)
    out += "only in B: " + k + "\n";
  if (c.settingsDifferences.empty()) {
    std::snprintf(line, sizeof line, "score B/A: %.3f (same settings: the scores compare)\n", c.scoreRatio);
    out += line;
  } else {
    out += "settings differ, so the scores do not compare:";
    for (const std::string& d : c.settingsDifferences)
      out += " " + d + ";";
    out += "\n";
  }
  return out;
}

FleetComparison compareFleet(const std::vector<BenchReport>& reports)
{
  FleetComparison f;
  if (reports.empty()) return f;
  const size_t n = reports.size();
  std::map<std::string, size_t> rowOf;
  const auto row = [&](const std::string& key) -> FleetRow& {
    const auto [it, added] = rowOf.try_emplace(key, f.rows.size());
    if (added)
      f.rows.push_back(FleetRow{key, std::vector<double>(n, 0.0), std::vector<double>(n, 0.0), std::vector<bool>(n, false)});
    return f.rows[it->second];
  };
  for (size_t k = 0; k < n; ++k) {
    f.devices.push_back(reports[k].device.name);
    f.scores.push_back(reports[k].score);
    // Against the first: the same matching, ratios and noise test as a comparison of two.
    const ReportComparison c = compareReports(reports[0], reports[k]);
    f.settingsDifferences.push_back(k == 0 ? std::vector<std::string>{} : c.settingsDifferences);
    for (const BenchCaseResult& r : reports[k].cases)
      row(r.benchCase.key()).milliseconds[k] = r.frameMilliseconds();
    for (const CaseComparison& cc : c.cases) {
      FleetRow& r = row(cc.key);
      r.speed[k] = cc.speedup;
      r.significant[k] = k > 0 && cc.significant;
    }
  }
  return f;
}

std::string formatFleet(const FleetComparison& c, const std::vector<std::string>& names)
{
  std::string out;
  char line[1024];
  for (size_t k = 0; k < names.size(); ++k) {
    std::snprintf(line, sizeof line, "[%zu] %s: %s\n", k + 1, names[k].c_str(), k < c.devices.size() ? c.devices[k].c_str() : "");
    out += line;
  }
  int width = 44;  // the case column fits the longest key
  for (const FleetRow& r : c.rows)
    width = std::max(width, int(std::min<size_t>(r.key.size(), 200)));
  std::snprintf(line, sizeof line, "%-*s", width, "case");
  out += line;
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string ms = "[" + std::to_string(k + 1) + "] ms";
    std::snprintf(line, sizeof line, " %10s", ms.c_str());
    out += line;
    if (k > 0) {
      std::snprintf(line, sizeof line, " %8s", ("vs [1]"));
      out += line;
    }
  }
  out += "\n";
  for (const FleetRow& r : c.rows) {
    std::snprintf(line, sizeof line, "%-*s", width, r.key.c_str());
    out += line;
    for (size_t k = 0; k < r.milliseconds.size(); ++k) {
      if (r.milliseconds[k] > 0.0)
        std::snprintf(line, sizeof line, " %10.3f", r.milliseconds[k]);
      else
        std::snprintf(line, sizeof line, " %10s", "-");
      out += line;
      if (k == 0) continue;
      if (r.speed[k] > 0.0)
        std::snprintf(line, sizeof line, " %7.3f%c", r.speed[k], r.significant[k] ? '*' : ' ');
      else
        std::snprintf(line, sizeof line, " %8s", "-");
      out += line;
    }
    out += "\n";
  }
  std::snprintf(line, sizeof line, "%-*s", width, "score (Mpixels/s, geometric mean)");
  out += line;
  for (size_t k = 0; k < c.scores.size(); ++k) {
    std::snprintf(line, sizeof line, " %10.1f", c.scores[k]);
    out += line;
    if (k == 0) continue;
    if (c.scores[0] > 0.0 && c.settingsDifferences[k].empty())
      std::snprintf(line, sizeof line, " %7.3f ", c.scores[k] / c.scores[0]);
    else
      std::snprintf(line, sizeof line, " %8s", "-");
    out += line;
  }
  out += "\nvs [1]: [1]'s frame time / this one's (above 1: faster than [1]); *: beyond the two runs' noise; -: not in both\n";
  for (size_t k = 1; k < c.settingsDifferences.size(); ++k) {
    if (c.settingsDifferences[k].empty()) continue;
    std::snprintf(line, sizeof line, "[%zu]'s settings differ from [1]'s, so their scores do not compare:", k + 1);
    out += line;
    for (const std::string& d : c.settingsDifferences[k])
      out += " " + d + ";";
    out += "\n";
  }
  return out;
}

}  // namespace shadelab
