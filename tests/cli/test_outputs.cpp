// Every file shadelab writes (EXR, PNG, bench and test JSON) goes through one writer: special files
// are written in place and stay special, a full disk is exit 1 with the old file intact and nothing
// left behind, a signal leaves no temporary file, an output never overwrites an input.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>

#include <gtest/gtest.h>

#include "testing/full_disk.h"
#include "testing/run.h"
#include "testing/temp_dir.h"

using shadelab::testing::FullDisk;
using shadelab::testing::runShadelab;
using shadelab::testing::TempDirTest;
namespace fs = std::filesystem;

namespace {

class Outputs : public TempDirTest {
protected:
  Outputs() : TempDirTest("outputs") {}

  static std::string slurp(const fs::path& p)
  {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  static void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
  static std::vector<std::string> names(const fs::path& d)
  {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(d))
      v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
  // A tiny .shtest file for the test --json cases.
  std::string shtest() const
  {
    const std::string p = path("one.shtest");
    put(p, "TEST(Tiny, Passes) { EXPECT_EQ(1, 1); }\n");
    return p;
  }
};

// Reads a FIFO to its end on a thread; the bytes come back from get(). If the writer never opened
// it, release() lets the reader finish.
class FifoReader {
public:
  explicit FifoReader(fs::path fifo) : fifo_(std::move(fifo))
  {
    EXPECT_EQ(::mkfifo(fifo_.c_str(), 0644), 0);
    bytes_ = std::async(std::launch::async, [p = fifo_] {
      std::ifstream in(p, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), {});
    });
  }
  std::string get()
  {
    if (bytes_.wait_for(std::chrono::milliseconds(200)) != std::future_status::ready) {
      const int fd = ::open(fifo_.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) ::close(fd);
    }
    return bytes_.get();
  }

private:
  fs::path fifo_;
  std::future<std::string> bytes_;
};

bool isFifo(const fs::path& p)
{
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

bool isCharDevice(const fs::path& p)
{
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

}  // namespace

TEST_F(Outputs, FifosAreWrittenThroughAndStayFifos)
{
  FifoReader exr(dir / "exr.fifo"), png(dir / "png.fifo");
  const auto r = runShadelab("render --validate -W 16 -H 16 -o " + path("exr.fifo") + " --png " + path("png.fifo"));
  const std::string exrBytes = exr.get(), pngBytes = png.get();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(exrBytes.substr(0, 4), std::string("\x76\x2f\x31\x01", 4)) << "the EXR magic number";
  EXPECT_EQ(pngBytes.substr(1, 3), "PNG");
  EXPECT_TRUE(isFifo(dir / "exr.fifo"));
  EXPECT_TRUE(isFifo(dir / "png.fifo"));
  EXPECT_EQ(names(dir), (std::vector<std::string>{"exr.fifo", "png.fifo"}));
}

TEST_F(Outputs, JsonReportsIntoFifos)
{
  const std::string test = shtest();
  FifoReader testJson(dir / "test.fifo");
  const auto t = runShadelab("test --validate " + test + " --json " + path("test.fifo"));
  const std::string testBytes = testJson.get();
  EXPECT_EQ(t.exitCode, 0) << t.err;
  EXPECT_NE(testBytes.find("\"Passes\""), std::string::npos) << testBytes;
  EXPECT_TRUE(isFifo(dir / "test.fifo"));

  FifoReader benchJson(dir / "bench.fifo");
  const auto b = runShadelab("bench --validate -W 16 -H 16 --frames 1 --warmup 0 --json " + path("bench.fifo"));
  const std::string benchBytes = benchJson.get();
  EXPECT_EQ(b.exitCode, 0) << b.err;
  EXPECT_NE(benchBytes.find("\"cases\""), std::string::npos) << benchBytes;
  EXPECT_TRUE(isFifo(dir / "bench.fifo"));
}

TEST_F(Outputs, DeviceNodesAreWrittenAndStayDevices)
{
  // Nodes of this test's own (the kernel's null and full devices), never the system's /dev/null.
  if (::mknod(path("null").c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0 ||
      ::mknod(path("full").c_str(), S_IFCHR | 0666, makedev(1, 7)) != 0)
    GTEST_SKIP() << "cannot create device nodes here (needs root and a filesystem that allows them)";
  const auto ok = runShadelab("render --validate -W 16 -H 16 -o " + path("null") + " --png " + path("null"));
  EXPECT_EQ(ok.exitCode, 0) << ok.err;
  EXPECT_TRUE(isCharDevice(dir / "null"));

  // A write error on a device is an error.
  for (const std::string& args : {"render --validate -W 16 -H 16 -o " + path("full"),
                                  "render --validate -W 16 -H 16 -o " + path("null") + " --png " + path("full"),
                                  "test --validate " + shtest() + " --json " + path("full")}) {
    const auto r = runShadelab(args);
    EXPECT_EQ(r.exitCode, 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << args << ": " << r.err;
    EXPECT_TRUE(isCharDevice(dir / "full"));
  }
  // Standard output too: brdf eval's CSV on a full device.
  const std::string command = std::string(SHADELAB_BINARY) + " brdf eval lambert --theta-in 0 --theta-out 0 --phi-out 0 >" +
                              path("full") + " 2>" + path("err.txt");
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
  EXPECT_NE(slurp(dir / "err.txt").find("standard output"), std::string::npos) << slurp(dir / "err.txt");
}

TEST_F(Outputs, AFullDiskFailsEveryOutputAndKeepsTheOldFiles)
{
  FullDisk disk(dir / "full");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root); the full-disk case is not checked";
  for (const char* name : {"old.exr", "old.png", "old.json", "test.json"})
    put(disk.dir() / name, std::string("previous ") + name);
  disk.fill();
  const std::string full = disk.dir().string() + "/";
  const std::string test = shtest();
  for (const std::string& args : {"render --validate -W 64 -H 64 -o " + full + "old.exr",
                                  "render --validate -W 64 -H 64 -o " + path("new.exr") + " --png " + full + "old.png",
                                  "bench --validate -W 16 -H 16 --frames 1 --warmup 0 --json " + full + "old.json",
                                  "test --validate " + test + " --json " + full + "test.json"}) {
    const auto r = runShadelab(args);
    EXPECT_EQ(r.exitCode, 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(r.err.find(".tmp"), std::string::npos) << "the message names the output, not a temporary file: " << r.err;
  }
  for (const char* name : {"old.exr", "old.png", "old.json", "test.json"})
    EXPECT_EQ(slurp(disk.dir() / name), std::string("previous ") + name);
  EXPECT_EQ(names(disk.dir()), (std::vector<std::string>{".filler", "old.exr", "old.json", "old.png", "test.json"}));
}

TEST_F(Outputs, AnUnwritableTestReportFailsBeforeRunning)
{
  const auto r = runShadelab("test --validate " + shtest() + " --json " + path("nope/x.json"));
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("RUN"), std::string::npos) << "refused before any case ran: " << r.out;
}

TEST_F(Outputs, ATerminatedWriteLeavesNoTemporaryFile)
{
  put(dir / "old.exr", "previous render");
  // A 2048x1024 float EXR without compression is 32 MB: long enough to catch it being written.
  const std::string out = path("old.exr");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    ::execl(SHADELAB_BINARY, SHADELAB_BINARY, "render", "--validate", "-W", "2048", "-H", "1024", "--tessellation", "2",
            "--exr-type", "float", "--exr-compression", "none", "-o", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The output being written: an unnamed file in the output's folder among the process's files.
  bool writing = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!writing && std::chrono::steady_clock::now() < deadline && ::waitpid(pid, nullptr, WNOHANG) == 0) {
    std::error_code ec;
    for (const auto& fd : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
      const std::string target = fs::read_symlink(fd.path(), ec).string();
      if (target.rfind(dir.string() + "/", 0) == 0 && target.find("old.exr") == std::string::npos) writing = true;
    }
    if (!writing) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!writing) GTEST_SKIP() << "the render finished before its output was seen being written";
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  EXPECT_EQ(names(dir), std::vector<std::string>{"old.exr"});
  EXPECT_EQ(slurp(dir / "old.exr"), "previous render");
}

TEST_F(Outputs, AnOutputNeverOverwritesAnInput)
{
  put(dir / "s.gltf", "{\"asset\": {\"version\": \"2.0\"}}");
  put(dir / "m.brdf", "::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(1); }\n::end shader\n");
  fs::create_hard_link(dir / "s.gltf", dir / "link.exr");
  fs::create_symlink(dir / "s.gltf", dir / "sym.exr");
  for (const std::string& args : {"render --validate " + path("s.gltf") + " -o " + path("s.gltf"),
                                  "render --validate " + path("s.gltf") + " -o " + path("link.exr"),
                                  "render --validate " + path("s.gltf") + " -o " + path("sym.exr"),
                                  "render --validate -o " + path("m.brdf") + " --brdf " + path("m.brdf"),
                                  "render --validate -o " + path("a.exr") + " --png " + path("a.exr"),
                                  "render --validate -o " + path("a.exr") + " --png " + dir.string() + "/./a.exr",
                                  "test --validate " + shtest() + " --json " + path("one.shtest")}) {
    const auto r = runShadelab(args);
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("is the same file as"), std::string::npos) << args << ": " << r.err;
  }
  EXPECT_EQ(slurp(dir / "s.gltf"), "{\"asset\": {\"version\": \"2.0\"}}");
  EXPECT_FALSE(fs::exists(dir / "a.exr"));
}

TEST_F(Outputs, AReplacedFileKeepsItsModeAndSymlinksStay)
{
  put(dir / "private.exr", "old");
  fs::permissions(dir / "private.exr", fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  put(dir / "real.png", "old");
  fs::create_symlink("real.png", dir / "link.png");
  const auto r = runShadelab("render --validate -W 16 -H 16 -o " + path("private.exr") + " --png " + path("link.png"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(fs::status(dir / "private.exr").permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_NE(slurp(dir / "private.exr"), "old");
  EXPECT_TRUE(fs::is_symlink(dir / "link.png"));
  EXPECT_EQ(slurp(dir / "real.png").substr(1, 3), "PNG");
  EXPECT_EQ(names(dir), (std::vector<std::string>{"link.png", "private.exr", "real.png"}));
}

TEST_F(Outputs, NamesNearTheLengthLimitWork)
{
  const std::string name = std::string(250, 'n') + ".exr";  // 254 bytes: no room for a suffix
  const auto r = runShadelab("render --validate -W 16 -H 16 -o " + path(name));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(names(dir), std::vector<std::string>{name});
}
