// `shadelab farm slurm --submit` on a real Slurm: each test starts a single-node cluster on this
// machine (slurm_cluster.sh: munged, slurmctld and slurmd as root, everything under the build
// folder), submits through shadelab, waits for the jobs and checks what they wrote against a local
// render, bit for bit; the cluster is stopped after each test, also when it fails (and by the
// script's watchdog should this process be killed). Skips where it cannot run: not root, or
// slurm-wlm and munge not installed (tools/setup installs them).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "image/exr.h"
#include "testing/run.h"

namespace shadelab {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using testing::runShadelab;

struct Shell {
  int exitCode = -1;
  std::string out;
};

// Runs `command` under sh, stdout captured, stderr to the test's log.
Shell sh(const std::string& command)
{
  Shell r;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) return r;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0)
    r.out.append(buffer, n);
  const int status = ::pclose(p);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return r;
}

double seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

std::string slurp(const fs::path& p)
{
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The number after "NAME: " in farm slurm's output ("render job: 12 (tiles 1-4)").
std::string jobId(const std::string& out, const std::string& name)
{
  const auto at = out.find(name + ": ");
  if (at == std::string::npos) return "";
  const auto start = at + name.size() + 2;
  return out.substr(start, out.find_first_not_of("0123456789", start) - start);
}

// Every pixel of every layer and channel equal, bit for bit (a NaN equals itself).
void expectSamePixels(const fs::path& got, const fs::path& want)
{
  ASSERT_TRUE(fs::exists(got)) << got;
  ASSERT_TRUE(fs::exists(want)) << want;
  const ExrImage a = readExr(got), b = readExr(want);
  ASSERT_EQ(a.width, b.width) << got;
  ASSERT_EQ(a.height, b.height) << got;
  const auto same = [&](const auto& x, const auto& y, const char* what) {
    ASSERT_EQ(x.size(), y.size()) << got << ": the " << what << " differ";
    for (const auto& [name, values] : x) {
      ASSERT_TRUE(y.count(name)) << got << ": " << what << " '" << name << "' not in " << want;
      const auto& other = y.at(name);
      ASSERT_EQ(values.size(), other.size()) << name;
      if (std::memcmp(values.data(), other.data(), values.size() * sizeof(float)) == 0) continue;
      size_t i = 0;
      while (std::memcmp(&values[i], &other[i], sizeof(float)) == 0)
        ++i;
      FAIL() << got << " and " << want << " differ in '" << name << "' at value " << i << ": " << values[i] << " vs " << other[i];
    }
  };
  same(a.layers, b.layers, "layers");
  same(a.channels, b.channels, "channels");
  EXPECT_EQ(a.channelTypes, b.channelTypes) << got;
}

bool renderSplits()
{
  const auto help = runShadelab("render --help");
  return help.out.find("--tile") != std::string::npos && help.out.find("--frames") != std::string::npos &&
         runShadelab("merge --help").exitCode == 0;
}

class Slurm : public ::testing::Test {
protected:
  void SetUp() override
  {
    // Short: the munge socket's path must fit a Unix socket address.
    dir_ = fs::path(SHADELAB_FARM_BUILD_DIR) / ("slurm-" + std::to_string(::getpid()));
    const auto started = Clock::now();
    const Shell s = sh("bash " SHADELAB_SLURM_CLUSTER " start " + dir_.string() + " --owner " + std::to_string(::getpid()) +
                       " 2>" + (dir_.string() + ".start.log"));
    const std::string log = slurp(dir_.string() + ".start.log");
    fs::remove(dir_.string() + ".start.log");
    if (s.exitCode == 77) GTEST_SKIP() << log;
    ASSERT_EQ(s.exitCode, 0) << log;
    running_ = true;
    ::setenv("SLURM_CONF", (dir_ / "slurm.conf").c_str(), 1);
    std::printf("cluster up in %.1f s: %s", seconds(started), log.c_str());
    work_ = dir_ / "work";
    fs::create_directories(work_);
  }

  void TearDown() override
  {
    if (!running_) return;
    sh("bash " SHADELAB_SLURM_CLUSTER " stop " + dir_.string());
    ::unsetenv("SLURM_CONF");
    if (HasFailure())
      std::printf("the cluster's logs and the jobs' files stay in %s\n", dir_.c_str());
    else
      fs::remove_all(dir_);
  }

  std::string path(const std::string& name) const { return (work_ / name).string(); }

  // Waits until every job in `ids` (comma separated) has ended and expects each to have
  // completed; on a failure or after `timeout` seconds, prints the jobs' and daemons' logs.
  void waitForJobs(const std::string& ids, double timeout = 150.0)
  {
    const auto started = Clock::now();
    std::string states;
    for (;;) {
      states = sh("squeue -h -t all -j " + ids + " -o '%i %T'").out;
      bool ended = !states.empty();
      std::istringstream lines(states);
      for (std::string id, state; lines >> id >> state;)
        ended = ended && (state == "COMPLETED" || state == "FAILED" || state == "CANCELLED" || state == "TIMEOUT" ||
                          state == "OUT_OF_MEMORY" || state == "NODE_FAIL" || state == "BOOT_FAIL" || state == "DEADLINE");
      if (ended || seconds(started) > timeout) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    std::istringstream lines(states);
    bool completed = !states.empty();
    for (std::string id, state; lines >> id >> state;)
      completed = completed && state == "COMPLETED";
    if (completed) return;
    std::string logs;
    for (const auto& e : fs::recursive_directory_iterator(dir_))
      if (e.path().extension() == ".log") logs += "--- " + e.path().string() + "\n" + slurp(e.path()) + "\n";
    FAIL() << "jobs " << ids << " after " << seconds(started) << " s:\n" << states << logs;
  }

  fs::path dir_, work_;
  bool running_ = false;
};

// The harness alone: a plain batch job runs and its dependent job after it.
TEST_F(Slurm, ClusterRunsAJobAndItsDependent)
{
  const std::string first =
    sh("sbatch --parsable -o " + path("first.log") + " --wrap 'hostname -s > " + path("first.txt") + "'").out;
  ASSERT_FALSE(first.empty());
  const std::string id = first.substr(0, first.find_first_of(";\n"));
  const std::string second = sh("sbatch --parsable --dependency=afterok:" + id + " -o " + path("second.log") + " --wrap 'cat " +
                                path("first.txt") + " > " + path("second.txt") + "'")
                               .out;
  waitForJobs(id + "," + second.substr(0, second.find_first_of(";\n")));
  EXPECT_EQ(slurp(path("second.txt")), sh("hostname -s").out);
}

TEST_F(Slurm, FourTilesMergeToTheLocalRender)
{
  if (!renderSplits()) GTEST_SKIP() << "shadelab render has no --tile/--frames or there is no shadelab merge on this branch yet";
  // The layers watch every render, the Slurm tasks' and the local ones alike.
  const std::string settings = " -W 160 -H 90 --validate";
  const auto submitted = Clock::now();
  const auto r =
    runShadelab("farm slurm --tiles 4 -o " + path("tiled.exr") + " --png " + path("tiled.png") + " --submit --" + settings);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string render = jobId(r.out, "render job"), merge = jobId(r.out, "merge job");
  ASSERT_FALSE(render.empty()) << r.out;
  ASSERT_FALSE(merge.empty()) << r.out;
  waitForJobs(render + "," + merge);
  const double farmSeconds = seconds(submitted);

  const auto local = Clock::now();
  const auto l = runShadelab("render" + settings + " -o " + path("local.exr"));
  ASSERT_EQ(l.exitCode, 0) << l.err;
  std::printf("4 tiles through Slurm: %.1f s from submission to the merged file; one local render: %.1f s\n", farmSeconds,
              seconds(local));
  expectSamePixels(path("tiled.exr"), path("local.exr"));
  EXPECT_TRUE(fs::exists(path("tiled.png")));
  for (int k = 1; k <= 4; ++k)
    EXPECT_TRUE(fs::exists(path("tiled.farm/tile-" + std::to_string(k) + "-of-4.exr"))) << k;
}

TEST_F(Slurm, TurntableFramesEqualLocalFrames)
{
  if (!renderSplits()) GTEST_SKIP() << "shadelab render has no --tile/--frames or there is no shadelab merge on this branch yet";
  // The layers watch every render, the Slurm tasks' and the local ones alike.
  const std::string settings = " -W 160 -H 90 --validate";
  const auto r = runShadelab("farm slurm --frames 0:2 --orbit 30 -o " + path("turn.####.exr") + " --submit --" + settings);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string id = jobId(r.out, "render job");
  ASSERT_FALSE(id.empty()) << r.out;
  waitForJobs(id);
  for (int f = 0; f <= 2; ++f) {
    const std::string frame = std::to_string(f);
    const auto l =
      runShadelab("render" + settings + " --frames " + frame + ":" + frame + " --orbit 30 -o " + path("local.####.exr"));
    ASSERT_EQ(l.exitCode, 0) << l.err;
    expectSamePixels(path("turn.000" + frame + ".exr"), path("local.000" + frame + ".exr"));
  }
  // The frames differ: the camera did turn.
  const ExrImage first = readExr(path("turn.0000.exr")), last = readExr(path("turn.0002.exr"));
  EXPECT_NE(first.layers.at(""), last.layers.at(""));
}

// A fleet of one node: srun starts one bench on it, its report named after the host, and
// --compare takes it with any number of others.
TEST_F(Slurm, BenchOnEveryNodeThenOneTable)
{
  const auto r =
    runShadelab("farm slurm --bench --nodes 1 -o " + path("fleet") +
                " --submit -- -W 32 -H 32 --frames 3 --warmup 0 --tessellation 8 --brdf lambert --shading phong --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string id = jobId(r.out, "bench job");
  ASSERT_FALSE(id.empty()) << r.out;
  waitForJobs(id);
  std::string host = sh("hostname -s").out;
  host.pop_back();
  const std::string report = path("fleet/bench-" + host + ".json");
  ASSERT_TRUE(fs::exists(report)) << slurp(path("fleet/bench-" + host + ".log"));
  const auto c = runShadelab("bench --compare " + report + " " + report + " " + report);
  ASSERT_EQ(c.exitCode, 0) << c.err;
  EXPECT_NE(c.out.find("[3] ms"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("lambert/phong/perspective/32x32"), std::string::npos) << c.out;
}

}  // namespace
}  // namespace shadelab
