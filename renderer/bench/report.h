// The benchmark report: what ran, where, with which settings, and each case's statistics. It goes
// out as a human table and as JSON (schema docs/bench.schema.json, version kBenchSchemaVersion).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bench/statistics.h"

namespace shadelab {

// Bumped whenever a key changes meaning or a required key is added (docs/bench.md).
constexpr int kBenchSchemaVersion = 1;

// Everything that changes the work; the score is comparable only where these are equal.
struct BenchSettings {
  std::string scene = "default";  // "default" or a glTF path
  std::vector<std::string> brdfs;
  std::vector<std::string> shadings;        // flat, gouraud, phong
  std::vector<std::string> interpolations;  // perspective, affine
  uint32_t width = 1920, height = 1080;
  uint32_t frames = 30;          // timed frames per case, when durationSeconds is 0
  double durationSeconds = 0.0;  // > 0: time each case for this long instead (at least 3 frames)
  uint32_t warmupFrames = 3;     // untimed frames after the first draw
  uint32_t tessellation = 32;    // default scene's sphere rings
  uint32_t lights = 0;           // > 0: a ring of this many point lights replaces the scene's lights
  std::string colorFormat = "rgba16f";
  std::string math = "precise";  // the models' pow, log, ...: shadelab's precise versions, or native (Variant::nativeMath)
  // "raster", or "ray": the ray tracer, with its maximum depth (the shadings and interpolations do
  // not apply; its cases' shading is "ray", their interpolation "-"). Both renderers take samples
  // per pixel (the Gaussian filter): a raster frame is then that many passes.
  std::string renderer = "raster";
  uint32_t spp = 1, maxDepth = 4;
  std::string filter = "gaussian";  // the pixel filter of spp > 1 (4 with box: one 4x MSAA pass where the device has it)
};

struct BenchCase {
  std::string brdf, shading, interpolation;
  uint32_t width = 0, height = 0;
  bool isNull = false;      // the floor: same geometry and vertex stage, trivial fragment shader
  std::string key() const;  // "blinn-phong/phong/perspective/1920x1080", what --compare matches on
};

struct BenchCaseResult {
  BenchCase benchCase;
  double pipelineSeconds = 0.0;                              // glslang + vkCreateGraphicsPipelines
  double firstDrawMilliseconds = 0.0;                        // the first submitted frame (lavapipe compiles here)
  SampleStats cpuMilliseconds;                               // submit to fence, host wall time
  std::optional<SampleStats> gpuMilliseconds;                // timestamps around the pass
  double mpixelsPerSecond = 0.0, mtrianglesPerSecond = 0.0;  // from the median frame time
  double ratioToNull = 0.0;                                  // median frame time over the null case's (same interpolation)
  // The frame time everything derives from: the GPU median when timestamps exist, else the CPU's.
  double frameMilliseconds() const { return gpuMilliseconds ? gpuMilliseconds->median : cpuMilliseconds.median; }
  double frameCv() const { return gpuMilliseconds ? gpuMilliseconds->cv : cpuMilliseconds.cv; }
};

struct BenchDevice {
  std::string name, type, driverName, driverInfo, driverVersion, apiVersion, uuid;
  uint32_t vendorId = 0, deviceId = 0;
  std::optional<double> timestampPeriodNs;
};

struct BenchHost {
  std::string cpuModel, os;
  uint32_t logicalCpus = 0;
};

struct BenchReport {
  int schemaVersion = kBenchSchemaVersion;
  std::string shadelabVersion, gitHash;
  BenchDevice device;
  BenchHost host;
  BenchSettings settings;
  uint64_t triangles = 0;   // drawn per frame, summed over instances
  uint32_t lightCount = 0;  // lights in the benchmarked scene
  std::string timeSource;   // "gpu" (timestamps) or "cpu"
  std::vector<BenchCaseResult> cases;
  double score = 0.0;
  uint32_t validationMessages = 0;
  std::string startedAt;  // UTC, ISO 8601
  double elapsedSeconds = 0.0;
};

// Geometric mean of the non-null cases' Mpixels/s (the null cases alone when there are no
// others); 0 when there are no cases. A geometric mean so that each case weighs the same whatever
// its absolute speed, and a ratio of two scores is the mean of the per-case ratios.
double benchScore(const std::vector<BenchCaseResult>& cases);

// The JSON report; reportFromJson throws Error on text that is not a schema-1 report.
std::string reportToJson(const BenchReport& report);
BenchReport reportFromJson(const std::string& text, const std::string& name);

// The human table: one line per case, then the score and what it may be compared with.
std::string formatReport(const BenchReport& report);

}  // namespace shadelab
