// shadelab test FILE...: runs the cases of .shtest files on the device and reports them the way
// GoogleTest does ([ RUN      ], [       OK ], [  FAILED  ], a summary); exits 1 when any fails.
// --list prints the cases without touching the device (ctest discovery uses it).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "commands.h"
#include "error.h"
#include "image/atomic_file.h"
#include "options.h"
#include "shtest/filter.h"
#include "shtest/parse.h"
#include "shtest/report.h"
#include "shtest/runner.h"
#include "vk/context.h"

namespace shadelab {
namespace {

using namespace shtest;

struct TestArgs {
  std::vector<std::string> files;
  std::string filter;
  bool list = false;
  bool printGlsl = false;
  std::string json;
  std::string device;
  bool validate = false;
  std::vector<std::string> includeDirs;
  std::vector<std::string> defines;
  double timeout = 10.0;
  double compileTimeout = 300.0;
  uint32_t maxFailures = 16;
  uint32_t maxIterations = 65000;
};

std::string plural(size_t n, const char* word) { return std::to_string(n) + " " + word + (n == 1 ? "" : "s"); }

void printErrors(const std::vector<SourceError>& errors)
{
  for (const SourceError& e : errors)
    std::fprintf(stderr, "%s\n", e.toString().c_str());
}

void listCases(const std::vector<ShtestFile>& files, const std::string& filter)
{
  bool bad = false;
  for (const ShtestFile& f : files) {
    printErrors(f.errors);
    bad = bad || !f.errors.empty();
    std::string suite;
    for (const TestCase& tc : f.cases) {
      if (!filterMatches(filter, tc.fullName())) continue;
      if (tc.suite != suite) std::printf("%s.\n", tc.suite.c_str());
      suite = tc.suite;
      if (tc.isGrid)
        std::printf("  %s  # TEST_GRID %u\n", tc.name.c_str(), tc.grid);
      else
        std::printf("  %s\n", tc.name.c_str());
    }
  }
  if (bad) throw Error("the files above have errors");
}

// Everything the summary needs; also printed by the watchdog just before the process exits.
struct Session {
  const TestArgs* args = nullptr;
  std::vector<ShtestFile> files;
  std::vector<CompiledFile> compiled;
  std::vector<FileReport> reports;
  std::vector<std::vector<size_t>> selected;
  std::vector<std::string> failedNames;
  std::vector<std::string> badFiles;
  std::string device;
  size_t ran = 0, passed = 0, total = 0;
  double compileMs = 0, pipelineMs = 0, caseMs = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

  void summary(bool interrupted)
  {
    const double totalMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::printf("\n[==========] %s from %s ran. (%.1f ms total: compile %.1f ms, pipelines %.1f ms, cases %.1f ms)\n",
                plural(ran, "test").c_str(), plural(files.size(), "file").c_str(), totalMs, compileMs, pipelineMs, caseMs);
    if (interrupted) std::printf("[  ABORTED ] the watchdog stopped the run; %s not run.\n", plural(total - ran, "test").c_str());
    std::printf("[  PASSED  ] %s.\n", plural(passed, "test").c_str());
    for (const std::string& f : badFiles)
      std::printf("[  FAILED  ] %s\n", f.c_str());
    if (!failedNames.empty()) {
      std::printf("[  FAILED  ] %s, listed below:\n", plural(failedNames.size(), "test").c_str());
      for (const std::string& n : failedNames)
        std::printf("[  FAILED  ] %s\n", n.c_str());
      std::printf("\n %zu FAILED TEST%s\n", failedNames.size(), failedNames.size() == 1 ? "" : "S");
    }
    std::fflush(stdout);
    if (!args->json.empty()) {
      try {
        writeFileAtomically(args->json, jsonReport(reports, device, totalMs));
      } catch (const Error& e) {
        // The watchdog's path exits 1 right after this; the ordinary one fails the run with it.
        if (interrupted) std::fprintf(stderr, "shadelab: %s\n", e.what());
        jsonError = e.what();
      }
    }
  }
  std::string jsonError;
};

void runTests(const TestArgs& a)
{
  Session s;
  s.args = &a;
  for (const std::string& path : a.files) {
    checkInputFile("FILE", path);
    if (std::ifstream in(path, std::ios::binary);
        in && std::find(std::istreambuf_iterator<char>(in), {}, '\0') != std::istreambuf_iterator<char>())
      throw Error(path + ": is not a text file (it holds NUL bytes); expected a .shtest file");
    ShtestFile& file = s.files.emplace_back(loadShtest(path));
    if (file.errors.empty() && file.cases.empty()) file.errors.push_back({path, 0, "no TEST or TEST_GRID cases in the file"});
  }
  for (const std::string& d : a.defines) {
    const std::string name = d.substr(0, d.find('='));
    const bool identifier =
      !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
      std::all_of(name.begin(), name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
    if (!identifier)
      throw UsageError("-D " + d + ": NAME must be an identifier (letters, digits and _, not starting with a digit)");
  }
  if (a.list) return listCases(s.files, a.filter);
  if (a.printGlsl) {
    for (const ShtestFile& f : s.files) {
      printErrors(f.errors);
      std::fputs(generateShader(f).c_str(), stdout);
    }
    return;
  }

  if (!a.json.empty()) {
    checkWritable(a.json);
    std::vector<NamedPath> inputs;
    for (const std::string& f : a.files)
      inputs.push_back({"FILE", f});
    checkDistinctFiles({{"--json", a.json}}, inputs);
  }

  RunOptions options;
  options.recordsPerCase = a.maxFailures;
  options.watchdogSeconds = a.timeout;
  options.compileTimeoutSeconds = a.compileTimeout;
  options.maxIterations = a.maxIterations;
  for (const std::string& d : a.includeDirs)
    options.includeDirs.emplace_back(d);
  for (const std::string& d : a.defines) {
    const size_t eq = d.find('=');
    options.defines.emplace_back(d.substr(0, eq), eq == std::string::npos ? "1" : d.substr(eq + 1));
  }

  // Parse and compile everything first: a typo shows up before the device starts.
  s.compiled.resize(s.files.size());
  for (size_t f = 0; f < s.files.size(); ++f) {
    const ShtestFile& file = s.files[f];
    std::vector<size_t> chosen;
    for (size_t c = 0; c < file.cases.size(); ++c)
      if (filterMatches(a.filter, file.cases[c].fullName())) chosen.push_back(c);
    s.total += chosen.size();
    s.selected.push_back(chosen);
    if (!file.errors.empty()) {
      printErrors(file.errors);
      s.badFiles.push_back(file.path + " (" + plural(file.errors.size(), "error") + ", not run)");
      continue;
    }
    if (chosen.empty()) continue;
    s.compiled[f] = compileShtest(file, chosen, options);
    s.compileMs += s.compiled[f].compileMs;
    printErrors(s.compiled[f].warnings);
    if (!s.compiled[f].ok()) {
      printErrors(s.compiled[f].errors);
      s.badFiles.push_back(file.path + " (did not compile, " + plural(s.compiled[f].errors.size(), "error") + ")");
    }
  }

  if (!a.filter.empty()) std::printf("Note: shader test filter = %s\n", a.filter.c_str());
  std::printf("[==========] Running %s from %s.\n", plural(s.total, "test").c_str(), plural(s.files.size(), "file").c_str());
  std::unique_ptr<Context> ctx;
  const bool anyToRun = [&] {
    for (size_t f = 0; f < s.files.size(); ++f)
      if (s.compiled[f].ok() && !s.selected[f].empty()) return true;
    return false;
  }();
  if (anyToRun) {
    ctx = std::make_unique<Context>(ContextOptions{.validation = a.validate, .device = a.device});
    s.device = ctx->deviceInfo().name;
    std::printf("[----------] device %s (%s)%s\n", s.device.c_str(), ctx->deviceInfo().typeString().c_str(),
                a.validate ? ", validation on" : "");
  }
  const uint32_t messagesBefore = ctx ? ctx->validationLog().count.load() : 0;
  uint32_t attributed = 0;

  s.reports.resize(s.files.size());
  for (size_t f = 0; f < s.files.size(); ++f) {
    const ShtestFile& file = s.files[f];
    FileReport& report = s.reports[f];
    report.file = &file;
    report.compiled = file.errors.empty() && !s.selected[f].empty() ? &s.compiled[f] : nullptr;
    if (!report.compiled || !s.compiled[f].ok()) {
      for (size_t c : s.selected[f]) {
        CaseResult r;
        r.testCase = &file.cases[c];
        r.error = "not run: the file has errors";
        report.run.cases.push_back(r);
      }
      continue;
    }
    std::string suite;
    RunCallbacks cb;
    cb.caseStarted = [&](const TestCase& tc) {
      if (tc.suite != suite) {
        size_t n = 0;
        for (size_t c : s.selected[f])
          n += file.cases[c].suite == tc.suite;
        std::printf("[----------] %s from %s (%s)\n", plural(n, "test").c_str(), tc.suite.c_str(), file.path.c_str());
        suite = tc.suite;
      }
      std::printf("[ RUN      ] %s\n", tc.fullName().c_str());
      std::fflush(stdout);
    };
    cb.caseFinished = [&](const CaseResult& r) {
      ++s.ran;
      s.caseMs += r.ms;
      attributed += uint32_t(r.validationMessages.size());
      report.run.cases.push_back(r);
      std::fputs(describeCase(file, r, options.recordsPerCase).c_str(), stdout);
      const std::string name = r.testCase->fullName();
      if (r.status == CaseStatus::Passed) {
        ++s.passed;
        std::printf("[       OK ] %s (%.2f ms)\n", name.c_str(), r.ms);
      } else {
        std::string why = r.status == CaseStatus::TimedOut ? ", stopped by the watchdog" : "";
        if (r.testCase->isGrid) why += ", TEST_GRID " + std::to_string(r.testCase->grid);
        std::printf("[  FAILED  ] %s%s (%.2f ms)\n", name.c_str(), why.c_str(), r.ms);
        s.failedNames.push_back(name);
      }
      std::fflush(stdout);
    };
    cb.watchdogFired = [&](const std::string& what) {
      std::fprintf(stderr,
                   "shadelab: %s: %s. A running shader cannot be stopped (lavapipe cannot preempt it), so shadelab "
                   "exits now; the remaining cases do not run.\n",
                   file.path.c_str(), what.c_str());
      for (size_t c = report.run.cases.size(); c < s.selected[f].size(); ++c) {
        CaseResult r;
        r.testCase = &file.cases[s.selected[f][c]];
        r.error = "not run: the watchdog stopped the run";
        report.run.cases.push_back(r);
      }
      s.summary(true);
    };
    const FileRun run = runShtest(*ctx, file, s.compiled[f], options, cb);
    report.run.pipelineMs = run.pipelineMs;
    report.run.runMs = run.runMs;
    s.pipelineMs += report.run.pipelineMs;
  }
  s.summary(false);
  if (!s.jsonError.empty()) throw Error(s.jsonError);
  const uint32_t stray = ctx ? ctx->validationLog().count.load() - messagesBefore - attributed : 0;
  if (stray > 0) throw Error("the validation layer reported " + plural(stray, "message") + " outside any case (see above)");
  if (!s.failedNames.empty() || !s.badFiles.empty())
    throw Error(std::to_string(s.failedNames.size()) + " of " + plural(s.total, "test") + " failed" +
                (s.badFiles.empty() ? "" : ", " + plural(s.badFiles.size(), "file") + " had errors"));
}

}  // namespace

void addTestCommand(CLI::App& app)
{
  auto a = std::make_shared<TestArgs>();
  CLI::App* cmd = app.add_subcommand("test", "Run the TEST and TEST_GRID cases of .shtest files on the device");
  cmd->add_option("files", a->files, ".shtest files")->required();
  cmd->add_option("--filter", a->filter,
                  "Run only cases whose suite.name matches: GoogleTest syntax, POS[:POS][-NEG[:NEG]] with * and ?");
  cmd->add_flag("--list", a->list, "List the cases (suite. then indented names) without running them");
  cmd->add_flag("--print-glsl", a->printGlsl, "Print the generated compute shader of each file instead of running it");
  cmd->add_option("--json", a->json, "Also write the results as JSON to this file");
  cmd->add_option("--device", a->device, "Device index or name substring (see shadelab devices)");
  cmd->add_flag("--validate", a->validate, "Enable VK_LAYER_KHRONOS_validation; any message fails the run");
  cmd->add_option("-I,--include-dir", a->includeDirs, "Folder #include searches after the file's own");
  cmd->add_option("-D,--define", a->defines, "NAME[=VALUE] defined before the file (VALUE defaults to 1)");
  cmd->add_option("--timeout", a->timeout, "Watchdog: seconds one case may run before shadelab reports it and exits")
    ->check(finiteNumber(0.001, 3600.0))
    ->capture_default_str();
  cmd
    ->add_option("--compile-timeout", a->compileTimeout,
                 "Watchdog for the driver's compile: seconds one program (up to 256 cases) may take to compile")
    ->check(finiteNumber(0.001, 3600.0))
    ->capture_default_str();
  cmd->add_option("--max-failures", a->maxFailures, "Failures recorded per case; more are counted as dropped")
    ->check(CLI::Range(1u, 65536u))
    ->capture_default_str();
  cmd
    ->add_option("--max-iterations", a->maxIterations,
                 "Loop bound: iterations one invocation may run in the file's own loops, all together, before the case is "
                 "stopped there (lavapipe silently ends loop nests after 65535)")
    ->check(CLI::Range(1u, 0xffffffffu))
    ->capture_default_str();
  cmd->callback([a] { runTests(*a); });
}

}  // namespace shadelab
