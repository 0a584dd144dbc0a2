// shadelab farm slurm: a render split into tiles or frames, or a benchmark run on many nodes, as
// sbatch scripts (slurm_script.h) that Slurm schedules, retries and accounts for; --submit hands
// them to sbatch. Nothing here schedules, queues or waits (docs/farm.md).
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "error.h"
#include "frame_sequence.h"
#include "image/atomic_file.h"
#include "options.h"
#include "shadelab/version.h"
#include "slurm_script.h"

extern char** environ;

namespace shadelab {

namespace fs = std::filesystem;

namespace {

std::vector<std::string>& passedThrough()
{
  static std::vector<std::string> words;
  return words;
}

struct FarmArgs {
  std::string scene;
  int64_t tiles = 0;
  std::string frames;
  double orbit = 0.0;
  bool bench = false;
  int64_t nodes = 0;
  std::string output, png;
  SlurmResources resources;
  std::string script;
  bool submit = false;
};

// Slurm's default MaxArraySize is 1001: array indices 0 to 1000.
constexpr int64_t kDefaultMaxArrayIndex = 1000;

// A value that goes into an #SBATCH line, where sbatch splits at whitespace and reads quotes.
void checkSbatchValue(const std::string& role, const std::string& value)
{
  if (value.find_first_of(" \t\n\r\"'\\") != std::string::npos)
    throw UsageError(role + " '" + value + "': whitespace, quotes and backslashes cannot go into an #SBATCH line");
}

std::string absolute(const std::string& path) { return fs::absolute(path).lexically_normal().string(); }

// The options after -- must be ones the subcommand takes, and none that farm sets per task: they
// are parsed here by the subcommand's own parser (without running it), so a typo fails now, not
// in every task of the array.
void checkPassedThrough(const char* subcommand, const std::string& scene, const std::vector<std::string>& words,
                        const std::vector<std::string>& reserved, const std::vector<std::string>& trailing)
{
  for (const std::string& w : words)
    for (const std::string& r : reserved)
      if (w == r || w.rfind(r + "=", 0) == 0 || (r.size() == 2 && w.rfind(r, 0) == 0))
        throw UsageError("'" + w + "' after --: farm slurm sets " + r + " itself (give -o, --png, --tiles, --frames or " +
                         "--orbit to farm slurm, before --)");
  CLI::App app;
  if (std::string(subcommand) == "render")
    addRenderCommand(app);
  else
    addBenchCommand(app);
  // Parsed and checked, stop before the subcommand's callback would run it. (Replacing that
  // callback would free the options' storage, which it owns.)
  struct Parsed {};
  app.parse_complete_callback([] { throw Parsed{}; });
  std::vector<std::string> args{"shadelab", subcommand};
  if (!scene.empty()) args.push_back(scene);
  args.insert(args.end(), words.begin(), words.end());
  args.insert(args.end(), trailing.begin(), trailing.end());
  std::vector<const char*> argv;
  for (const std::string& w : args)
    argv.push_back(w.c_str());
  try {
    app.parse(int(argv.size()), argv.data());
  } catch (const Parsed&) {
  } catch (const CLI::CallForHelp&) {
    throw UsageError(std::string("--help after --: see shadelab ") + subcommand + " --help for the options passed through");
  } catch (const CLI::ParseError& e) {
    throw UsageError(std::string("the ") + subcommand + " options after --: " + e.what());
  }
}

// The folder of logs (and tiles) beside OUT: out.exr -> out.farm, turn.####.exr -> turn.farm.
std::string workFolderFor(const std::string& output)
{
  const fs::path p(output);
  std::string stem = p.stem().string();
  stem.erase(std::remove(stem.begin(), stem.end(), '#'), stem.end());
  while (!stem.empty() && (stem.back() == '.' || stem.back() == '_' || stem.back() == '-'))
    stem.pop_back();
  if (stem.empty()) stem = "frames";
  return (p.parent_path() / (stem + ".farm")).string();
}

std::string jobNameFor(const std::string& output)
{
  std::string name = "shadelab-" + fs::path(workFolderFor(output)).stem().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return name;
}

// The merge script beside the render script: x/render.sbatch -> x/render.merge.sbatch.
std::string mergeScriptFor(const std::string& renderScript)
{
  const fs::path p(renderScript);
  return (p.parent_path() / (p.stem().string() + ".merge" + p.extension().string())).string();
}

std::string findOnPath(const std::string& program)
{
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return candidate.string();
    start = end + 1;
  }
  return "";
}

// Runs `sbatch --parsable ARGS... SCRIPT` and returns the job id it prints ("12", or "12;cluster"
// on a federation). sbatch's own messages go to our stderr as they are.
std::string sbatch(const std::string& sbatchPath, const std::vector<std::string>& args)
{
  std::vector<std::string> words{sbatchPath, "--parsable"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words)
    argv.push_back(w.data());
  argv.push_back(nullptr);
  int out[2];
  if (::pipe(out) != 0) throw Error(std::string("cannot run sbatch: pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, out[0]);
  posix_spawn_file_actions_addclose(&actions, out[1]);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, sbatchPath.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]);
  std::string text;
  if (spawned == 0) {
    char buffer[256];
    ssize_t n;
    while ((n = ::read(out[0], buffer, sizeof buffer)) > 0 || (n < 0 && errno == EINTR))
      if (n > 0) text.append(buffer, size_t(n));
  }
  ::close(out[0]);
  if (spawned != 0) throw Error("cannot run " + sbatchPath + ": " + std::strerror(spawned));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  const std::string what = "sbatch " + args.back();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(
      what + " failed (" +
      (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status)) : "signal " + std::to_string(WTERMSIG(status))) +
      "; its message is above)");
  const std::string id = text.substr(0, text.find_first_of(";\n"));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw Error(what + ": expected a job id from --parsable, got '" + text + "'");
  return id;
}

void writeScript(const std::string& path, const std::string& text)
{
  writeFileAtomically(path, text);
  std::printf("wrote %s\n", path.c_str());
}

void runFarmSlurm(const FarmArgs& a)
{
  const int modes = (a.tiles != 0) + !a.frames.empty() + a.bench;
  if (modes == 0) throw UsageError("give --tiles N (one image in N tiles), --frames A:B (a sequence) or --bench (a fleet)");
  if (modes > 1) throw UsageError("--tiles, --frames and --bench each say what to run: give one");
  if (a.orbit != 0.0 && a.frames.empty()) throw UsageError("--orbit turns the camera from frame to frame: it needs --frames A:B");
  if (a.nodes != 0 && !a.bench) throw UsageError("--nodes applies to --bench (a render's tasks take one node each)");
  if (a.output.empty()) throw UsageError(a.bench ? "-o DIR: the folder of the reports is required" : "-o OUT is required");
  if (a.bench && !a.png.empty()) throw UsageError("--png applies to renders, not to --bench");
  checkSbatchValue("--partition", a.resources.partition);
  checkSbatchValue("--constraint", a.resources.constraint);
  checkSbatchValue("--time", a.resources.time);

  FarmJob job;
  std::error_code ec;
  job.shadelab = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) throw Error(std::string("/proc/self/exe: cannot find the shadelab binary: ") + ec.message());
  job.workingDirectory = fs::current_path().string();
  checkSbatchValue("the current folder", job.workingDirectory);
  job.writtenBy = std::string("shadelab ") + SHADELAB_VERSION + " (" + SHADELAB_GIT_HASH + ")";
  job.resources = a.resources;
  const std::string output = absolute(a.output);
  const std::string png = a.png.empty() ? "" : absolute(a.png);
  const std::string scene = a.scene.empty() || a.scene == "default" ? a.scene : absolute(a.scene);
  if (!scene.empty() && scene != "default") {
    if (!fs::exists(scene)) throw Error("SCENE " + a.scene + ": no such file");
    checkInputFile("SCENE", scene);
  }
  const std::vector<std::string>& words = passedThrough();
  // Before anything is written: --submit without Slurm's client commands writes nothing.
  const std::string sbatchPath = a.submit ? findOnPath("sbatch") : "";
  if (a.submit && sbatchPath.empty())
    throw Error(
      "--submit: sbatch is not on PATH (Slurm's client commands); without --submit the scripts are written for you to submit");

  if (a.bench) {
    checkPassedThrough("bench", scene, words, {"--json", "--compare"}, {});
    const int64_t nodes = a.nodes == 0 ? 1 : a.nodes;
    fs::create_directories(output, ec);
    if (ec || !fs::is_directory(output)) throw Error("-o " + a.output + ": cannot create the folder: " + ec.message());
    checkSbatchValue("-o", output);
    job.workFolder = output;
    job.jobName = "shadelab-bench";
    job.command = {"bench"};
    if (!scene.empty()) job.command.push_back(scene);
    job.command.insert(job.command.end(), words.begin(), words.end());
    const std::string script = a.script.empty() ? output + "/bench.sbatch" : absolute(a.script);
    writeScript(script, benchScript(job, nodes, output, script));
    if (!a.submit) {
      std::printf("submit with:  sbatch %s\nthen compare: shadelab bench --compare %s/bench-*.json\n", shellQuote(script).c_str(),
                  shellQuote(output).c_str());
      return;
    }
    std::printf("bench job: %s\n", sbatch(sbatchPath, {script}).c_str());
    return;
  }

  const std::vector<std::string> reserved{"-o", "--output", "--png", "--tile", "--region", "--frames", "--frame", "--orbit"};
  checkPassedThrough("render", scene, words, reserved, {"-o", output});
  checkWritable(output);
  if (!png.empty()) checkWritable(png);
  if (!png.empty() && png == output) throw UsageError("--png names the same file as -o");
  std::pair<int64_t, int64_t> frameRange;
  if (a.tiles != 0) {
    if (hasFrameNumber(output)) throw UsageError("-o " + a.output + ": a # pattern names frames; --tiles makes one image");
  } else {
    frameRange = parseFrameRange(a.frames);
    if (!hasFrameNumber(output))
      throw UsageError("-o " + a.output + ": --frames needs a run of # for the frame number (OUT.####.exr)");
    if (!png.empty() && !hasFrameNumber(png))
      throw UsageError("--png " + a.png + ": --frames needs a run of # for the frame number (OUT.####.png)");
  }
  job.workFolder = workFolderFor(output);
  checkSbatchValue("the work folder", job.workFolder);
  job.jobName = jobNameFor(output);
  job.command = {"render"};
  if (!scene.empty()) job.command.push_back(scene);
  job.command.insert(job.command.end(), words.begin(), words.end());
  fs::create_directories(job.workFolder, ec);
  if (ec || !fs::is_directory(job.workFolder)) throw Error(job.workFolder + ": cannot create the work folder: " + ec.message());
  const std::string script = a.script.empty() ? job.workFolder + "/render.sbatch" : absolute(a.script);

  if (a.tiles != 0) {
    if (a.tiles > kDefaultMaxArrayIndex)
      std::fprintf(stderr, "shadelab: note: --tiles %lld needs MaxArraySize above %lld in slurm.conf (the default is 1001)\n",
                   static_cast<long long>(a.tiles), static_cast<long long>(kDefaultMaxArrayIndex));
    const std::string merge = mergeScriptFor(script);
    writeScript(script, tileRenderScript(job, a.tiles, script, merge));
    writeScript(merge, tileMergeScript(job, a.tiles, output, png, script, merge));
    if (!a.submit) {
      std::printf("submit with:\n  jid=$(sbatch --parsable %s) && sbatch --dependency=afterok:${jid%%%%;*} %s\n",
                  shellQuote(script).c_str(), shellQuote(merge).c_str());
      return;
    }
    const std::string renderId = sbatch(sbatchPath, {script});
    std::printf("render job: %s (tiles 1-%lld)\n", renderId.c_str(), static_cast<long long>(a.tiles));
    std::fflush(stdout);
    try {
      std::printf("merge job: %s (after %s succeeds)\n", sbatch(sbatchPath, {"--dependency=afterok:" + renderId, merge}).c_str(),
                  renderId.c_str());
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + "; the tiles are queued as job " + renderId + ": submit the merge by hand (sbatch " +
                  "--dependency=afterok:" + renderId + " " + merge + ") or scancel " + renderId);
    }
    return;
  }

  const auto [first, last] = frameRange;
  if (last > kDefaultMaxArrayIndex)
    std::fprintf(
      stderr,
      "shadelab: note: frame %lld is array index %lld: it needs MaxArraySize above it in slurm.conf (the default is 1001)\n",
      static_cast<long long>(last), static_cast<long long>(last));
  writeScript(script, frameScript(job, first, last, a.orbit, output, png, script));
  if (!a.submit) {
    std::printf("submit with:  sbatch %s\n", shellQuote(script).c_str());
    return;
  }
  std::printf("render job: %s (frames %lld-%lld)\n", sbatch(sbatchPath, {script}).c_str(), static_cast<long long>(first),
              static_cast<long long>(last));
}

}  // namespace

int takeFarmPassThrough(int argc, char** argv)
{
  if (argc < 2 || std::string(argv[1]) != "farm") return argc;
  for (int i = 2; i < argc; ++i)
    if (std::string(argv[i]) == "--") {
      passedThrough().assign(argv + i + 1, argv + argc);
      return i;
    }
  return argc;
}

void addFarmCommand(CLI::App& app)
{
  CLI::App* farm = app.add_subcommand("farm", "Split a render or a benchmark into tasks for a cluster's scheduler");
  farm->require_subcommand(1);
  auto args = std::make_shared<FarmArgs>();
  CLI::App* cmd = farm->add_subcommand(
    "slurm", "Write (and with --submit, submit) sbatch scripts: a job array over tiles or frames, or a bench per node");
  cmd->footer(
    "Render (or bench) options go after --, passed to each task's shadelab render (bench) as they are:\n"
    "  shadelab farm slurm scene.glb --tiles 16 -o out.exr --submit -- -W 3840 -H 2160 --renderer ray --spp 64\n"
    "docs/farm.md has the scripts, re-running a failed task and the bench fleet.");
  cmd->add_option("SCENE", args->scene, "A .gltf or .glb file; omitted (or 'default'): the built-in sphere grid");
  CLI::Option* tiles = cmd->add_option("--tiles", args->tiles, "Render one image as N bands of rows, merged when all are done")
                         ->check(finiteNumber(1, 65536));
  CLI::Option* frames = cmd->add_option("--frames", args->frames, "Render frames A:B, one array task per frame (index = frame)");
  cmd->add_option("--orbit", args->orbit, "With --frames: degrees the camera turns about the scene's centre per frame")
    ->check(finiteNumber(-360, 360));
  CLI::Option* bench = cmd->add_flag("--bench", args->bench, "Run shadelab bench --json once on each node instead");
  tiles->excludes(frames)->excludes(bench);
  frames->excludes(bench);
  cmd->add_option("--nodes", args->nodes, "With --bench: how many nodes (one report each; default 1)")
    ->check(finiteNumber(1, 100000));
  cmd->add_option("-o,--output", args->output,
                  "The merged EXR, the OUT.####.exr pattern of --frames, or the reports' folder of --bench");
  cmd->add_option("--png", args->png, "Also a PNG preview (OUT.####.png with --frames)");
  cmd->add_option("--partition", args->resources.partition, "#SBATCH --partition")->check(nonEmpty());
  cmd->add_option("--gpus-per-task", args->resources.gpusPerTask, "GPUs each task asks for (--gres=gpu:G; 0: none)")
    ->check(finiteNumber(0, 1024));
  cmd->add_option("--cpus-per-task", args->resources.cpusPerTask, "CPUs each task asks for (lavapipe renders on them)")
    ->check(finiteNumber(1, 65536));
  cmd->add_option("--constraint", args->resources.constraint, "#SBATCH --constraint: node features, e.g. a GPU type")
    ->check(nonEmpty());
  cmd->add_option("--time", args->resources.time, "#SBATCH --time: each task's limit (MINUTES, HH:MM:SS, D-HH)")
    ->check(nonEmpty());
  cmd->add_option("--script", args->script, "Where to write the (render) script; default: in the work folder beside OUT");
  cmd->add_flag("--submit", args->submit, "Submit with sbatch and print the job ids (else print how to)");
  cmd->callback([args] { runFarmSlurm(*args); });
}

}  // namespace shadelab
