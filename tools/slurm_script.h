// The sbatch scripts of `shadelab farm slurm` (docs/farm.md): plain bash a person can read, edit,
// submit by hand and run locally, each task one shadelab command. Only text here; cmd_farm.cpp
// checks the options, writes the files and submits them.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab {

// The word as bash reads it back unchanged: as it is when it holds only safe characters, else in
// single quotes.
std::string shellQuote(std::string_view word);

// What every job of a farm asks Slurm for; empty or 0: the cluster's default (no #SBATCH line).
struct SlurmResources {
  std::string partition, constraint, time;
  int64_t gpusPerTask = 0;  // --gres=gpu:G
  int64_t cpusPerTask = 0;
};

// What every script shares: the binary that runs each task, the folder tasks start in (so relative
// paths among the passed-through options mean what they meant where the script was written), the
// work folder of logs (and tiles), and a name for the jobs.
struct FarmJob {
  std::string shadelab;  // absolute path of the shadelab binary
  std::string workingDirectory;
  std::string workFolder;
  std::string jobName;
  std::string writtenBy;             // "shadelab 0.9.0 (abc1234)", for the header comment
  std::vector<std::string> command;  // subcommand, scene and passed-through options, unquoted
  SlurmResources resources;
};

// Tiles: an array 1..N, task K renders `--tile K/N` to WORK/tile-K-of-N.exr. The merge script
// (submitted with --dependency=afterok on the array) assembles them into `output` (and `png`,
// tone-mapped by the render options' --exposure and --tonemap).
std::string tileRenderScript(const FarmJob& job, int64_t tiles, const std::string& renderScript, const std::string& mergeScript);
std::string tileMergeScript(const FarmJob& job, int64_t tiles, const std::string& output, const std::string& png,
                            const std::string& renderScript, const std::string& mergeScript);
std::string tileName(const std::string& workFolder, int64_t k, int64_t n);

// Frames: an array A..B (array index = frame number), task F renders `--frames A:B --frame F` with the
// orbit into the `#` patterns `output` (and `png`).
std::string frameScript(const FarmJob& job, int64_t first, int64_t last, double orbitDegrees, const std::string& output,
                        const std::string& png, const std::string& script);

// Bench: one job of `nodes` whole nodes, srun starting one `shadelab bench --json` on each, every
// report named after its host: REPORTS/bench-HOST.json.
std::string benchScript(const FarmJob& job, int64_t nodes, const std::string& reports, const std::string& script);

// The shortest text that reads back as `v` (30, 7.5, 0.1).
std::string shortestNumber(double v);

}  // namespace shadelab
