// shadelab merge: the tiles of a split render (render --tile/--region) back into one image.
#include <cstdio>

#include "commands.h"
#include "error.h"
#include "image/atomic_file.h"
#include "image/exr_merge.h"
#include "image/png.h"
#include "options.h"

namespace shadelab {
namespace {

struct MergeArgs {
  std::vector<std::string> tiles;
  std::string output, png;
  float exposure = 0.0f;
  std::string tonemap = "clamp";
};

void runMerge(const MergeArgs& a)
{
  const auto curve = parseToneCurve(a.tonemap);
  if (!curve) throw UsageError("--tonemap " + a.tonemap + ": expected clamp, reinhard or aces");
  std::vector<NamedPath> inputs;
  std::vector<std::filesystem::path> tiles;
  for (const std::string& t : a.tiles) {
    checkInputFile("TILE", t);
    inputs.push_back({"TILE", t});
    tiles.emplace_back(t);
  }
  checkWritable(a.output);
  if (!a.png.empty()) checkWritable(a.png);
  checkDistinctFiles({{"-o", a.output}, {"--png", a.png}}, inputs);
  const MergedImage merged = mergeExrTiles(tiles, a.output);
  if (!a.png.empty())
    writePngPreview(a.png, merged.width, merged.height, merged.rgba.data(), ToneMap{.exposure = a.exposure, .curve = *curve});
  std::printf("shadelab: merged %zu tiles into %s%s%s (%ux%u)\n", tiles.size(), a.output.c_str(), a.png.empty() ? "" : " and ",
              a.png.c_str(), merged.width, merged.height);
}

}  // namespace

void addMergeCommand(CLI::App& app)
{
  auto args = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand(
    "merge", "Assemble the tiles of a split render (render --tile/--region) into one EXR, checking they belong together");
  cmd->add_option("TILE", args->tiles, "The tiles' EXR files, in any order")->required()->check(nonEmpty());
  cmd->add_option("-o,--output", args->output, "Output EXR file")->required();
  cmd->add_option("--png", args->png, "Also write a tone-mapped PNG preview of the whole image");
  cmd->add_option("--exposure", args->exposure, "PNG preview exposure in stops")
    ->capture_default_str()
    ->check(finiteNumber(-64, 64));
  cmd->add_option("--tonemap", args->tonemap, "PNG preview tone curve: clamp, reinhard or aces")->capture_default_str();
  cmd->callback([args] { runMerge(*args); });
}

}  // namespace shadelab
