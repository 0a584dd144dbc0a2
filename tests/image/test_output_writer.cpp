// The output writer itself: nothing visible before commit, the temporary file removed on every
// failure and on SIGINT/SIGTERM/SIGHUP, write errors reported with the target's name.
#include <signal.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "error.h"
#include "image/atomic_file.h"
#include "testing/full_disk.h"
#include "testing/temp_dir.h"

using namespace shadelab;
using shadelab::testing::TempDirTest;
namespace fs = std::filesystem;

namespace {

class Writer : public TempDirTest {
protected:
  Writer() : TempDirTest("writer") {}
  size_t entries(const fs::path& d) const { return size_t(std::distance(fs::directory_iterator(d), fs::directory_iterator())); }
  static std::string slurp(const fs::path& p)
  {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
};

}  // namespace

TEST_F(Writer, NothingIsVisibleBeforeCommit)
{
  std::ofstream(dir / "out.txt") << "old";
  {
    OutputWriter w(dir / "out.txt");
    w.write("new", 3);
    EXPECT_EQ(entries(dir), 1u);
    EXPECT_EQ(slurp(dir / "out.txt"), "old");
    w.commit();
  }
  EXPECT_EQ(slurp(dir / "out.txt"), "new");
  EXPECT_EQ(entries(dir), 1u);
}

TEST_F(Writer, AnAbandonedWriteLeavesTheOldFileAndNoTemporary)
{
  std::ofstream(dir / "out.txt") << "old";
  for (OutputWriter::Temp temp : {OutputWriter::Temp::Unnamed, OutputWriter::Temp::Named}) {
    {
      OutputWriter w(dir / "out.txt", temp);
      w.write("partial", 7);
    }
    EXPECT_EQ(slurp(dir / "out.txt"), "old");
    EXPECT_EQ(entries(dir), 1u);
  }
}

TEST_F(Writer, TerminationSignalsRemoveTheNamedTemporaryFile)
{
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    EXPECT_EXIT(
      {
        OutputWriter w(dir / "out.txt", OutputWriter::Temp::Named);
        w.write("partial", 7);
        if (entries(dir) != 1)  // the named temporary file is there until the signal
          ::_exit(3);
        ::raise(sig);
        ::_exit(4);
      },
      ::testing::KilledBySignal(sig), "");
    EXPECT_EQ(entries(dir), 0u) << strsignal(sig);
  }
}

TEST_F(Writer, AFullDiskIsAnErrorNamingTheTarget)
{
  shadelab::testing::FullDisk disk(dir / "full");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  std::ofstream(disk.dir() / "out.txt") << "old";
  disk.fill();
  const std::string big(1 << 20, 'x');
  for (OutputWriter::Temp temp : {OutputWriter::Temp::Unnamed, OutputWriter::Temp::Named}) {
    try {
      OutputWriter w(disk.dir() / "out.txt", temp);
      w.write(big.data(), big.size());
      w.commit();
      ADD_FAILURE() << "the write succeeded on a full disk";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()), (disk.dir() / "out.txt").string() + ": cannot write: No space left on device");
    }
    EXPECT_EQ(slurp(disk.dir() / "out.txt"), "old");
    EXPECT_EQ(entries(disk.dir()), 2u);  // out.txt and the filler
  }
}

TEST_F(Writer, SameFilesAreRefused)
{
  std::ofstream(dir / "in.gltf") << "{}";
  fs::create_hard_link(dir / "in.gltf", dir / "hard.exr");
  EXPECT_THROW(checkDistinctFiles({{"-o", dir / "hard.exr"}}, {{"SCENE", dir / "in.gltf"}}), UsageError);
  EXPECT_THROW(checkDistinctFiles({{"-o", dir / "new.exr"}, {"--png", dir / "sub/../new.exr"}}, {}), UsageError);
  EXPECT_NO_THROW(checkDistinctFiles({{"-o", dir / "a.exr"}, {"--png", dir / "a.png"}}, {{"SCENE", dir / "in.gltf"}}));
  EXPECT_NO_THROW(checkDistinctFiles({{"-o", dir / "a.exr"}, {"--png", ""}}, {{"SCENE", ""}}));
}
