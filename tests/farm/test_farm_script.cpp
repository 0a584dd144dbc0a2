// `shadelab farm slurm` without Slurm: the scripts it writes (array range, dependency, gres, the
// task's command line as bash expands it) and its usage errors (exit 2, nothing written).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "testing/run.h"

namespace shadelab {
namespace {

namespace fs = std::filesystem;
using testing::runShadelab;

std::string slurp(const fs::path& p)
{
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class FarmScript : public ::testing::Test {
protected:
  void SetUp() override
  {
    dir_ = fs::temp_directory_path() / ("shadelab-farm-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // What the script's task runs for array index `index`, one word a line: the script with the
  // shadelab binary swapped for printf, so bash's own expansion and quoting are what is checked.
  std::string taskWords(const std::string& script, int index) const
  {
    std::string text = slurp(script);
    const std::string binary = SHADELAB_BINARY;
    for (size_t at; (at = text.find("exec " + binary)) != std::string::npos;)
      text.replace(at, 5 + binary.size(), "exec printf '%s\\n'");
    std::ofstream(path("stub.sh")) << text;
    const std::string out = path("stub.out");
    const std::string command = "SLURM_ARRAY_TASK_ID=" + std::to_string(index) + " bash " + path("stub.sh") + " > " + out;
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return slurp(out);
  }

  fs::path dir_;
};

TEST_F(FarmScript, TilesAreAnArrayThenAMergeAfterIt)
{
  const auto r = runShadelab("farm slurm --tiles 4 -o " + path("out.exr") + " --png " + path("out.png") +
                             " --partition gpu --gpus-per-task 2 --constraint h100 --time 10 -- -W 160 -H 90 --spp 4 "
                             "--camera 'front cam'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string work = path("out.farm");
  const std::string render = slurp(work + "/render.sbatch"), merge = slurp(work + "/render.merge.sbatch");
  EXPECT_TRUE(contains(render, "#!/bin/bash\n"));
  EXPECT_TRUE(contains(render, "#SBATCH --array=1-4\n")) << render;
  EXPECT_TRUE(contains(render, "#SBATCH --partition=gpu\n"));
  EXPECT_TRUE(contains(render, "#SBATCH --gres=gpu:2\n"));
  EXPECT_TRUE(contains(render, "#SBATCH --constraint=h100\n"));
  EXPECT_TRUE(contains(render, "#SBATCH --time=10\n"));
  EXPECT_TRUE(contains(render, "#SBATCH --chdir=" + fs::current_path().string() + "\n"));
  EXPECT_TRUE(contains(render, "#SBATCH --output=" + work + "/render-%A_%a.log\n"));
  EXPECT_TRUE(contains(render, "sbatch --array=K " + work + "/render.sbatch")) << "how to re-run a tile";
  EXPECT_TRUE(contains(render, "exec " + std::string(SHADELAB_BINARY) + " render -W 160 -H 90 --spp 4 --camera 'front cam'"));
  EXPECT_EQ(taskWords(work + "/render.sbatch", 3),
            "render\n-W\n160\n-H\n90\n--spp\n4\n--camera\nfront cam\n--tile\n3/4\n-o\n" + work + "/tile-3-of-4.exr\n");

  EXPECT_TRUE(contains(merge, "#SBATCH --partition=gpu\n"));
  EXPECT_FALSE(contains(merge, "--gres")) << "the merge needs no GPU";
  EXPECT_EQ(taskWords(work + "/render.merge.sbatch", 0), "merge\n" + work + "/tile-1-of-4.exr\n" + work + "/tile-2-of-4.exr\n" +
                                                           work + "/tile-3-of-4.exr\n" + work + "/tile-4-of-4.exr\n-o\n" +
                                                           path("out.exr") + "\n--png\n" + path("out.png") + "\n");
  EXPECT_TRUE(contains(r.out, "jid=$(sbatch --parsable " + work + "/render.sbatch) && sbatch --dependency=afterok:${jid%%;*} " +
                                work + "/render.merge.sbatch"))
    << r.out;
  EXPECT_FALSE(fs::exists(path("out.exr")));
}

TEST_F(FarmScript, TheMergeTakesThePreviewsToneMapping)
{
  const auto r = runShadelab("farm slurm --tiles 2 -o " + path("out.exr") + " --png " + path("out.png") +
                             " -- -W 64 -H 36 --exposure 1.5 --tonemap=aces");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string work = path("out.farm");
  EXPECT_EQ(taskWords(work + "/render.merge.sbatch", 0), "merge\n" + work + "/tile-1-of-2.exr\n" + work +
                                                           "/tile-2-of-2.exr\n-o\n" + path("out.exr") + "\n--png\n" +
                                                           path("out.png") + "\n--exposure\n1.5\n--tonemap=aces\n");
}

TEST_F(FarmScript, FramesAreAnArrayIndexedByFrame)
{
  const auto r = runShadelab("farm slurm --frames 0:2 --orbit 30 -o " + path("turn.####.exr") + " --png " +
                             path("turn.####.png") + " --script " + path("turn.sh") + " -- -W 64 -H 36");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string script = slurp(path("turn.sh"));
  EXPECT_TRUE(contains(script, "#SBATCH --array=0-2\n")) << script;
  EXPECT_FALSE(contains(script, "--gres")) << "no GPUs asked for";
  EXPECT_FALSE(contains(script, "--partition"));
  EXPECT_TRUE(contains(script, "#SBATCH --output=" + path("turn.farm") + "/render-%A_%a.log\n"));
  EXPECT_TRUE(fs::is_directory(path("turn.farm")));
  EXPECT_EQ(taskWords(path("turn.sh"), 2), "render\n-W\n64\n-H\n36\n--frames\n0:2\n--frame\n2\n--orbit\n30\n-o\n" +
                                             path("turn.####.exr") + "\n--png\n" + path("turn.####.png") + "\n");
  EXPECT_TRUE(contains(r.out, "sbatch " + path("turn.sh")));
}

TEST_F(FarmScript, SceneIsMadeAbsolute)
{
  std::ofstream(path("scene.gltf")) << "{}";  // read only by the tasks
  const auto cwd = fs::current_path();
  fs::current_path(dir_);
  const auto r = runShadelab("farm slurm scene.gltf --tiles 2 -o out.exr");
  fs::current_path(cwd);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(taskWords(path("out.farm/render.sbatch"), 1),
            "render\n" + path("scene.gltf") + "\n--tile\n1/2\n-o\n" + path("out.farm/tile-1-of-2.exr") + "\n");
}

TEST_F(FarmScript, BenchIsOneTaskOnEachWholeNode)
{
  const auto r = runShadelab("farm slurm --bench --nodes 3 --gpus-per-task 1 --constraint a100 -o " + path("fleet") +
                             " -- --brdf lambert -W 64 -H 64");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string script = slurp(path("fleet/bench.sbatch"));
  EXPECT_TRUE(contains(script, "#SBATCH --nodes=3\n")) << script;
  EXPECT_TRUE(contains(script, "#SBATCH --ntasks-per-node=1\n"));
  EXPECT_TRUE(contains(script, "#SBATCH --exclusive\n"));
  EXPECT_TRUE(contains(script, "#SBATCH --gres=gpu:1\n"));
  EXPECT_TRUE(contains(script, "#SBATCH --constraint=a100\n"));
  EXPECT_TRUE(contains(script, "srun --ntasks-per-node=1"));
  EXPECT_TRUE(contains(script, "--json \"$SHADELAB_REPORTS/bench-$(hostname -s).json\""));
  EXPECT_TRUE(contains(script, std::string(SHADELAB_BINARY) + " bench --brdf lambert -W 64 -H 64\n"));
  EXPECT_TRUE(contains(r.out, "shadelab bench --compare " + path("fleet") + "/bench-*.json"));
}

TEST_F(FarmScript, BadOptionsAreUsageErrorsThatWriteNothing)
{
  const std::string out = " -o " + path("out.exr");
  const std::vector<std::pair<std::string, std::string>> cases = {
    {"--tiles 0" + out, "--tiles"},
    {"--tiles 2 --frames 0:1" + out, "excludes"},
    {out, "give --tiles N"},
    {"--tiles 2 --gpus-per-task -1" + out, "--gpus-per-task"},
    {"--tiles 2 --bogus" + out, "--bogus"},
    {"--tiles 2" + out + " -- --bogus", "--bogus"},
    {"--tiles 2" + out + " -- --tile 1/2", "--tile"},
    {"--tiles 2" + out + " -- -o x.exr", "-o"},
    {"--tiles 2" + out + " -- --spp many", "--spp"},
    {"--frames 0:2" + out, "run of #"},
    {"--frames 2:1 -o " + path("t.####.exr"), "before the first"},
    {"--frames -1:2 -o " + path("t.####.exr"), "--frames"},
    {"--tiles 2 --orbit 30" + out, "--orbit"},
    {"--tiles 2 --nodes 2" + out, "--nodes"},
    {"--tiles 2 --partition 'a b'" + out, "--partition"},
    {"--bench -o " + path("fleet") + " -- --json x.json", "--json"},
  };
  for (const auto& [args, mentions] : cases) {
    const auto r = runShadelab("farm slurm " + args);
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
    EXPECT_TRUE(contains(r.err, mentions)) << args << ": " << r.err;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << args << ": one line (and the --help hint): " << r.err;
  }
  EXPECT_TRUE(fs::is_empty(dir_)) << "a refused command writes nothing";
  EXPECT_EQ(runShadelab("farm").exitCode, 2);
}

TEST_F(FarmScript, SubmitWithoutSbatchIsAClearError)
{
  const auto r = runShadelab("farm slurm --tiles 2 --submit -o " + path("out.exr"), "PATH=" + path("nowhere"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(contains(r.err, "sbatch is not on PATH")) << r.err;
}

}  // namespace
}  // namespace shadelab
