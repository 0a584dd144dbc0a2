// --compare A.json B.json: per-case ratios of two reports, flagged where the difference exceeds
// what the two runs' own frame-time noise allows. --compare with more reports (a fleet, one per
// device): one column per report, each against the first.
#pragma once

#include <string>
#include <vector>

#include "bench/report.h"

namespace shadelab {

struct CaseComparison {
  std::string key;
  double millisecondsA = 0.0, millisecondsB = 0.0;
  double speedup = 0.0;      // A's frame time / B's: above 1, B is faster
  double noise = 0.0;        // the relative difference the CVs allow (see noiseAllowance)
  bool significant = false;  // |speedup - 1| > noise
};

struct ReportComparison {
  std::vector<CaseComparison> cases;  // cases present in both, in A's order
  std::vector<std::string> onlyInA, onlyInB;
  std::vector<std::string> settingsDifferences;  // "width: 1920 vs 64"; the scores then don't compare
  double scoreRatio = 0.0;                       // B's score / A's
};

// The relative difference two runs with per-frame coefficients of variation cvA and cvB can show
// by noise alone: 2 * sqrt(cvA^2 + cvB^2), and never below 2% (run-to-run drift that no CV shows:
// clocks, placement, other processes).
double noiseAllowance(double cvA, double cvB);

ReportComparison compareReports(const BenchReport& a, const BenchReport& b);

// The human table of a comparison.
std::string formatComparison(const ReportComparison& c, const std::string& nameA, const std::string& nameB);

// Several reports: every case of any of them, the first report's in its order, then the others'.
struct FleetRow {
  std::string key;
  // Per report; 0 where the report lacks the case. speed: the first report's frame time / this
  // one's (above 1: faster than the first), 0 where either lacks it; the first's is 1.
  std::vector<double> milliseconds, speed;
  std::vector<bool> significant;  // beyond noiseAllowance of the two runs (the first's: false)
};

struct FleetComparison {
  std::vector<std::string> devices;  // each report's device name
  std::vector<FleetRow> rows;
  std::vector<double> scores;
  // Per report, what differs from the first's settings ("size: 1920x1080 vs 64x64"); where any
  // does, that score does not compare with the first's.
  std::vector<std::vector<std::string>> settingsDifferences;
};

FleetComparison compareFleet(const std::vector<BenchReport>& reports);

// One table, a column pair (ms, speed against the first) per report; `names` label the reports.
std::string formatFleet(const FleetComparison& c, const std::vector<std::string>& names);

}  // namespace shadelab
