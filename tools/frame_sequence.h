// Frame sequences, as render --frames and farm slurm --frames read them (docs/cli.md).
#pragma once

#include <cstdint>
#include <string>
#include <utility>

namespace shadelab {

// --frames A:B: frame numbers from 0 to 9999999 with A <= B; UsageError naming the option otherwise.
std::pair<int64_t, int64_t> parseFrameRange(const std::string& text);

// Whether the file's name (not its folder) has a run of '#' for the frame number.
bool hasFrameNumber(const std::string& pattern);

// OUT.####.exr: the last run of '#' in the file's name becomes the frame number, zero-padded to
// the run's length (pbrt's, Blender's and Nuke's convention). A name without one is kept.
std::string frameName(const std::string& pattern, int64_t frame);

}  // namespace shadelab
