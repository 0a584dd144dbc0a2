#include "bench/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "error.h"

namespace shadelab {

using nlohmann::json;

std::string BenchCase::key() const
{
  return brdf + "/" + shading + "/" + interpolation + "/" + std::to_string(width) + "x" + std::to_string(height);
}

double benchScore(const std::vector<BenchCaseResult>& cases)
{
  bool anyReal = false;
  for (const BenchCaseResult& c : cases)
    anyReal = anyReal || !c.benchCase.isNull;
  double logSum = 0.0;
  size_t n = 0;
  for (const BenchCaseResult& c : cases) {
    if (c.benchCase.isNull == anyReal || c.mpixelsPerSecond <= 0.0) continue;
    logSum += std::log(c.mpixelsPerSecond);
    ++n;
  }
  return n == 0 ? 0.0 : std::exp(logSum / double(n));
}

namespace {

json statsJson(const SampleStats& s)
{
  return {{"count", s.count}, {"median", s.median}, {"min", s.min}, {"max", s.max},
          {"mean", s.mean},   {"p95", s.p95},       {"cv", s.cv}};
}

// A hand-edited or damaged report must not compare as if it were one: every number in the schema
// is finite and at least 0, the counts fit their type and meet the schema's minimum.
void checkNumbers(const json& j, const std::string& where, const std::string& name)
{
  if (j.is_object()) {
    for (const auto& [key, value] : j.items())
      checkNumbers(value, where.empty() ? key : where + "." + key, name);
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i)
      checkNumbers(j[i], where + "[" + std::to_string(i) + "]", name);
  } else if (j.is_number()) {
    const double v = j.get<double>();
    if (!std::isfinite(v) || v < 0.0)
      throw Error(name + ": " + where + " is " + j.dump() + "; a bench report's numbers are finite and at least 0");
  }
}

uint32_t u32(const json& obj, const char* key, uint32_t min, const std::string& name)
{
  const json& v = obj.at(key);
  if (!v.is_number_unsigned() || v.get<uint64_t>() > UINT32_MAX || v.get<uint64_t>() < min)
    throw Error(name + ": " + key + " is " + v.dump() + "; expected an integer from " + std::to_string(min) + " to " +
                std::to_string(UINT32_MAX));
  return v.get<uint32_t>();
}

SampleStats statsFrom(const json& j, const std::string& name)
{
  SampleStats s;
  s.count = j.at("count").get<size_t>();
  s.median = j.at("median").get<double>();
  s.min = j.at("min").get<double>();
  s.max = j.at("max").get<double>();
  s.mean = j.at("mean").get<double>();
  s.p95 = j.at("p95").get<double>();
  s.cv = j.at("cv").get<double>();
  // A coefficient of variation of samples >= 0 is at most sqrt(count); a frame takes time.
  if (s.cv > std::sqrt(double(std::max<size_t>(s.count, 1))) || s.median <= 0.0 || s.min > s.median || s.median > s.max)
    throw Error(name + ": frame times " + j.dump() +
                " are not those of a run (median > 0, min <= median <= max, "
                "cv <= sqrt(count))");
  return s;
}

template <typename T>
json optionalJson(const std::optional<T>& v)
{
  return v ? json(*v) : json(nullptr);
}

}  // namespace

std::string reportToJson(const BenchReport& r)
{
  const BenchSettings& s = r.settings;
  json cases = json::array();
  for (const BenchCaseResult& c : r.cases) {
    const BenchCase& b = c.benchCase;
    cases.push_back({{"key", b.key()},
                     {"brdf", b.brdf},
                     {"shading", b.shading},
                     {"interpolation", b.interpolation},
                     {"width", b.width},
                     {"height", b.height},
                     {"null", b.isNull},
                     {"pipelineSeconds", c.pipelineSeconds},
                     {"firstDrawMilliseconds", c.firstDrawMilliseconds},
                     {"cpuMilliseconds", statsJson(c.cpuMilliseconds)},
                     {"gpuMilliseconds", c.gpuMilliseconds ? statsJson(*c.gpuMilliseconds) : json(nullptr)},
                     {"frameMilliseconds", c.frameMilliseconds()},
                     {"mpixelsPerSecond", c.mpixelsPerSecond},
                     {"mtrianglesPerSecond", c.mtrianglesPerSecond},
                     {"ratioToNull", c.ratioToNull}});
  }
  const json j = {
    {"schema", "shadelab-bench"},
    {"schemaVersion", r.schemaVersion},
    {"shadelab", {{"version", r.shadelabVersion}, {"gitHash", r.gitHash}}},
    {"device",
     {{"name", r.device.name},
      {"type", r.device.type},
      {"vendorId", r.device.vendorId},
      {"deviceId", r.device.deviceId},
      {"driverName", r.device.driverName},
      {"driverInfo", r.device.driverInfo},
      {"driverVersion", r.device.driverVersion},
      {"apiVersion", r.device.apiVersion},
      {"uuid", r.device.uuid},
      {"timestampPeriodNs", optionalJson(r.device.timestampPeriodNs)}}},
    {"host", {{"cpuModel", r.host.cpuModel}, {"logicalCpus", r.host.logicalCpus}, {"os", r.host.os}}},
    {"settings",
     {{"scene", s.scene},
      {"brdfs", s.brdfs},
      {"shadings", s.shadings},
      {"interpolations", s.interpolations},
      {"width", s.width},
      {"height", s.height},
      {"frames", s.frames},
      {"durationSeconds", s.durationSeconds},
      {"warmupFrames", s.warmupFrames},
      {"tessellation", s.tessellation},
      {"lights", s.lights},
      {"colorFormat", s.colorFormat},
      {"math", s.math},
      {"renderer", s.renderer},
      {"spp", s.spp},
      {"filter", s.filter},
      {"maxDepth", s.maxDepth}}},
    {"triangles", r.triangles},
    {"lightCount", r.lightCount},
    {"timeSource", r.timeSource},
    {"cases", cases},
    {"score",
     {{"value", r.score},
      {"definition", "geometric mean of the non-null cases' Mpixels/s (median frame time)"},
      {"comparableOnlyWith", "reports with identical settings"}}},
    {"validationMessages", r.validationMessages},
    {"startedAt", r.startedAt},
    {"elapsedSeconds", r.elapsedSeconds},
  };
  return j.dump(2) + "\n";
}

BenchReport reportFromJson(const std::string& text, const std::string& name)
{
  try {
    const json j = json::parse(text);
    checkNumbers(j, "", name);
    if (j.at("schema").get<std::string>() != "shadelab-bench") throw Error(name + ": not a shadelab bench report");
    BenchReport r;
    r.schemaVersion = j.at("schemaVersion").get<int>();
    if (r.schemaVersion != kBenchSchemaVersion)
      throw Error(name + ": bench report schema version " + std::to_string(r.schemaVersion) + ", this shadelab reads " +
                  std::to_string(kBenchSchemaVersion));
    r.shadelabVersion = j.at("shadelab").at("version").get<std::string>();
    r.gitHash = j.at("shadelab").at("gitHash").get<std::string>();
    const json& d = j.at("device");
    r.device.name = d.at("name").get<std::string>();
    r.device.type = d.at("type").get<std::string>();
    r.device.driverVersion = d.at("driverVersion").get<std::string>();
    r.device.driverName = d.at("driverName").get<std::string>();
    r.device.apiVersion = d.at("apiVersion").get<std::string>();
    r.device.vendorId = d.at("vendorId").get<uint32_t>();
    const json& s = j.at("settings");
    r.settings.scene = s.at("scene").get<std::string>();
    r.settings.brdfs = s.at("brdfs").get<std::vector<std::string>>();
    r.settings.shadings = s.at("shadings").get<std::vector<std::string>>();
    r.settings.interpolations = s.at("interpolations").get<std::vector<std::string>>();
    r.settings.width = u32(s, "width", 1, name);
    r.settings.height = u32(s, "height", 1, name);
    r.settings.frames = u32(s, "frames", 1, name);
    r.settings.durationSeconds = s.at("durationSeconds").get<double>();
    r.settings.warmupFrames = u32(s, "warmupFrames", 0, name);
    r.settings.tessellation = u32(s, "tessellation", 2, name);
    r.settings.lights = u32(s, "lights", 0, name);
    r.settings.colorFormat = s.at("colorFormat").get<std::string>();
    r.settings.math = s.value("math", "precise");         // reports before it was a setting were precise
    r.settings.renderer = s.value("renderer", "raster");  // and raster, before the ray tracer
    r.settings.spp = s.value("spp", 1u);
    r.settings.filter = s.value("filter", std::string("gaussian"));
    r.settings.maxDepth = s.value("maxDepth", 4u);
    r.triangles = j.at("triangles").get<uint64_t>();
    r.lightCount = j.at("lightCount").get<uint32_t>();
    r.timeSource = j.at("timeSource").get<std::string>();
    for (const json& c : j.at("cases")) {
      BenchCaseResult res;
      res.benchCase = {
        c.at("brdf").get<std::string>(), c.at("shading").get<std::string>(), c.at("interpolation").get<std::string>(),
        u32(c, "width", 1, name),        u32(c, "height", 1, name),          c.at("null").get<bool>()};
      res.pipelineSeconds = c.at("pipelineSeconds").get<double>();
      res.firstDrawMilliseconds = c.at("firstDrawMilliseconds").get<double>();
      res.cpuMilliseconds = statsFrom(c.at("cpuMilliseconds"), name + ": case " + c.at("brdf").dump());
      if (!c.at("gpuMilliseconds").is_null())
        res.gpuMilliseconds = statsFrom(c.at("gpuMilliseconds"), name + ": case " + c.at("brdf").dump());
      res.mpixelsPerSecond = c.at("mpixelsPerSecond").get<double>();
      res.mtrianglesPerSecond = c.at("mtrianglesPerSecond").get<double>();
      res.ratioToNull = c.at("ratioToNull").get<double>();
      r.cases.push_back(std::move(res));
    }
    r.score = j.at("score").at("value").get<double>();
    r.validationMessages = j.at("validationMessages").get<uint32_t>();
    r.startedAt = j.at("startedAt").get<std::string>();
    r.elapsedSeconds = j.at("elapsedSeconds").get<double>();
    return r;
  } catch (const json::exception& e) {
    throw Error(name + ": not a valid bench report: " + e.what());
  }
}

namespace {
std::string format(const char* fmt, auto... args)
{
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}
}  // namespace

std::string formatReport(const BenchReport& r)
{
  const BenchSettings& s = r.settings;
  std::string out;
  out += format("shadelab %s (%s) bench on %s (%s, driver %s %s, Vulkan %s)\n", r.shadelabVersion.c_str(), r.gitHash.c_str(),
                r.device.name.c_str(), r.device.type.c_str(), r.device.driverName.c_str(), r.device.driverVersion.c_str(),
                r.device.apiVersion.c_str());
  out += format("host: %s, %u logical CPUs, %s\n", r.host.cpuModel.c_str(), r.host.logicalCpus, r.host.os.c_str());
  out += format("scene %s: %llu triangles, %u lights; %ux%u %s; %s frame times (%s)\n", s.scene.c_str(),
                (unsigned long long)r.triangles, r.lightCount, s.width, s.height, s.colorFormat.c_str(), r.timeSource.c_str(),
                s.durationSeconds > 0 ? format("%.3g s per case", s.durationSeconds).c_str()
                                      : format("%u frames per case", s.frames).c_str());
  int width = 44;  // the case column fits the longest key
  for (const BenchCaseResult& c : r.cases)
    width = std::max(width, int(std::min<size_t>(c.benchCase.key().size(), 200)));
  out += format("%-*s %9s %9s %9s %9s %9s %6s %9s %9s %7s\n", width, "case (brdf/shading/interpolation/size)", "pipe ms",
                "first ms", "median ms", "min ms", "p95 ms", "CV %", "Mpix/s", "Mtri/s", "x null");
  for (const BenchCaseResult& c : r.cases) {
    const SampleStats& t = c.gpuMilliseconds ? *c.gpuMilliseconds : c.cpuMilliseconds;
    out += format("%-*s %9.1f %9.1f %9.3f %9.3f %9.3f %6.1f %9.1f %9.2f %7.2f\n", width, c.benchCase.key().c_str(),
                  c.pipelineSeconds * 1e3, c.firstDrawMilliseconds, t.median, t.min, t.p95, t.cv * 100.0, c.mpixelsPerSecond,
                  c.mtrianglesPerSecond, c.ratioToNull);
  }
  out += format(
    "score %.2f: geometric mean of the non-null cases' Mpixels/s. Comparable only between runs with\n"
    "the same settings (scene, size, models, shadings, interpolations, tessellation, lights, format, math, renderer).\n",
    r.score);
  if (r.validationMessages > 0)
    out += format("warning: the validation layer reported %u messages; timings include its overhead\n", r.validationMessages);
  return out;
}

}  // namespace shadelab
