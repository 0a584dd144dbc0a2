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

}  // namespace shadelab
