#include "slurm_script.h"

#include <charconv>
#include <cstdio>

namespace shadelab {

std::string shellQuote(std::string_view word)
{
  const bool safe = !word.empty() && word.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                       "0123456789_./:=,+-@%") == std::string_view::npos;
  if (safe) return std::string(word);
  std::string q = "'";
  for (const char c : word)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string shortestNumber(double v)
{
  char text[32];
  const auto r = std::to_chars(text, text + sizeof text, v);
  return std::string(text, r.ptr);
}

std::string tileName(const std::string& workFolder, int64_t k, int64_t n)
{
  return workFolder + "/tile-" + std::to_string(k) + "-of-" + std::to_string(n) + ".exr";
}

namespace {

std::string sbatchLine(const std::string& option, const std::string& value) { return "#SBATCH --" + option + "=" + value + "\n"; }

// The #SBATCH lines every job of a farm shares; `gpus`: whether this job asks for the GPUs (the
// merge needs none).
std::string commonLines(const FarmJob& job, const std::string& name, bool gpus)
{
  std::string s = sbatchLine("job-name", name);
  s += sbatchLine("chdir", job.workingDirectory);
  const SlurmResources& r = job.resources;
  if (!r.partition.empty()) s += sbatchLine("partition", r.partition);
  if (gpus && !r.constraint.empty()) s += sbatchLine("constraint", r.constraint);
  if (gpus && r.gpusPerTask > 0) s += sbatchLine("gres", "gpu:" + std::to_string(r.gpusPerTask));
  if (gpus && r.cpusPerTask > 0) s += sbatchLine("cpus-per-task", std::to_string(r.cpusPerTask));
  if (!r.time.empty()) s += sbatchLine("time", r.time);
  return s;
}

// The task's command line: binary, the given words, then `extra` (already quoted, may use $f).
std::string commandLine(const FarmJob& job, const std::string& extra)
{
  std::string s = "exec " + shellQuote(job.shadelab);
  for (const std::string& w : job.command) {
    s += ' ';  // (" " + ... trips GCC 12's -Wstringop-overflow)
    s += shellQuote(w);
  }
  return s + " \\\n  " + extra + "\n";
}

std::string header(const FarmJob& job, const std::string& what)
{
  return "#!/bin/bash\n# " + what + "\n# Written by `shadelab farm slurm` (" + job.writtenBy + "); docs/farm.md.\n";
}

}  // namespace

std::string tileRenderScript(const FarmJob& job, int64_t tiles, const std::string& renderScript, const std::string& mergeScript)
{
  const std::string n = std::to_string(tiles);
  std::string s = header(job, "The " + n + " tiles of one image, one `shadelab render --tile K/" + n + "` per array task.");
  s += "#   submit:          jid=$(sbatch --parsable " + shellQuote(renderScript) + ")\n";
  s += "#                    sbatch --dependency=afterok:${jid%%;*} " + shellQuote(mergeScript) + "\n";
  s += "#   re-run tile K:   sbatch --array=K " + shellQuote(renderScript) + "   (then submit the merge again)\n";
  s += "#   run tile K here: SLURM_ARRAY_TASK_ID=K bash " + shellQuote(renderScript) + "\n";
  s += sbatchLine("array", "1-" + n);
  s += commonLines(job, job.jobName + "-tiles", true);
  s += sbatchLine("output", job.workFolder + "/render-%A_%a.log");
  s += "set -euo pipefail\n";
  s += "work=" + shellQuote(job.workFolder) + "\n";
  s += "k=$SLURM_ARRAY_TASK_ID\n";
  s += commandLine(job, "--tile \"$k/" + n + "\" -o \"$work/tile-$k-of-" + n + ".exr\"");
  return s;
}

std::string tileMergeScript(const FarmJob& job, int64_t tiles, const std::string& output, const std::string& png,
                            const std::string& renderScript, const std::string& mergeScript)
{
  const std::string n = std::to_string(tiles);
  std::string s = header(job, "Merges the " + n + " tiles that " + renderScript + " renders into " + output + ".");
  s += "# Submit it after that array, to run once every tile succeeded:\n";
  s += "#   sbatch --dependency=afterok:RENDER_JOB_ID " + shellQuote(mergeScript) + "\n";
  s += commonLines(job, job.jobName + "-merge", false);
  s += sbatchLine("output", job.workFolder + "/merge-%j.log");
  s += "set -euo pipefail\n";
  s += "work=" + shellQuote(job.workFolder) + "\n";
  s +=
    "exec " + shellQuote(job.shadelab) + " merge \"$work\"/tile-{1.." + n + "}-of-" + n + ".exr \\\n  -o " + shellQuote(output);
  if (!png.empty()) {
    s += " --png " + shellQuote(png);
    // The preview is the merge's: the tone mapping given for the render is given to it.
    for (size_t i = 0; i < job.command.size(); ++i) {
      const std::string& w = job.command[i];
      for (const char* option : {"--exposure", "--tonemap"}) {
        if (w == option && i + 1 < job.command.size())
          s += std::string(" ") + option + " " + shellQuote(job.command[i + 1]);
        else if (w.rfind(std::string(option) + "=", 0) == 0)
          s += ' ' + shellQuote(w);
      }
    }
  }
  return s + "\n";
}

std::string frameScript(const FarmJob& job, int64_t first, int64_t last, double orbitDegrees, const std::string& output,
                        const std::string& png, const std::string& script)
{
  const std::string range = std::to_string(first) + "-" + std::to_string(last);
  std::string s = header(job, "Frames " + range + " of a sequence, one `shadelab render --frames " + std::to_string(first) + ":" +
                                std::to_string(last) + " --frame F` per array task (F = the index).");
  s += "#   submit:           sbatch " + shellQuote(script) + "\n";
  s += "#   re-run frame F:   sbatch --array=F " + shellQuote(script) + "\n";
  s += "#   run frame F here: SLURM_ARRAY_TASK_ID=F bash " + shellQuote(script) + "\n";
  s += sbatchLine("array", range);
  s += commonLines(job, job.jobName + "-frames", true);
  s += sbatchLine("output", job.workFolder + "/render-%A_%a.log");
  s += "set -euo pipefail\n";
  s += "f=$SLURM_ARRAY_TASK_ID\n";
  // The whole sequence and the one frame: a --sweep runs over the sequence, not the task.
  std::string extra = "--frames " + std::to_string(first) + ":" + std::to_string(last) + " --frame \"$f\"";
  if (orbitDegrees != 0.0) extra += " --orbit " + shortestNumber(orbitDegrees);
  extra += " -o " + shellQuote(output);
  if (!png.empty()) extra += " --png " + shellQuote(png);
  s += commandLine(job, extra);
  return s;
}

std::string benchScript(const FarmJob& job, int64_t nodes, const std::string& reports, const std::string& script)
{
  const std::string n = std::to_string(nodes);
  std::string s = header(job, "`shadelab bench` once on each of " + n + " whole node" + (nodes > 1 ? "s" : "") +
                                ", each writing its report as bench-HOST.json.");
  s += "#   submit:  sbatch " + shellQuote(script) + "\n";
  s += "#   compare: shadelab bench --compare " + shellQuote(reports) + "/bench-*.json\n";
  s += sbatchLine("nodes", n);
  s += sbatchLine("ntasks-per-node", "1");
  s += "#SBATCH --exclusive\n";
  s += commonLines(job, job.jobName, true);
  s += sbatchLine("output", job.workFolder + "/bench-%j.log");
  s += "set -euo pipefail\n";
  s += "export SHADELAB_REPORTS=" + shellQuote(reports) + "\n";
  s += "# One task per node (an array could put two on one node); each names its report after its host.\n";
  s += "srun --ntasks-per-node=1 --output=\"$SHADELAB_REPORTS/bench-%N.log\" \\\n";
  s += "  bash -c 'exec \"$@\" --json \"$SHADELAB_REPORTS/bench-$(hostname -s).json\"' bench \\\n  ";
  s += shellQuote(job.shadelab);
  for (const std::string& w : job.command) {
    s += ' ';  // (" " + ... trips GCC 12's -Wstringop-overflow)
    s += shellQuote(w);
  }
  return s + "\n";
}

}  // namespace shadelab
