// Drawing PlotData with PLplot: axes, ticks, labels, legends and colour bars come from the library,
// the files from its cairo drivers (PNG, SVG, PDF). Written like every output: complete or not at all.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>

#include "plot/plot_data.h"

namespace shadelab {

// The formats a figure is written in, by the output's extension: "png", "svg", "pdf"; the slice
// also "exr" (writeSliceExr). Returns false for any other extension.
bool isFigureFormat(const std::filesystem::path& out);

// The figure of `data` in the format of `out`'s extension, width x height pixels (points for SVG
// and PDF). Throws Error naming `out` when PLplot fails; the target is then left as it was.
void drawPlot(const PlotData& data, const std::filesystem::path& out, uint32_t width, uint32_t height);

// The slice's f_r as a float RGB(A) EXR of 180 x 180 pixels, theta_h growing to the right and
// theta_d upwards as in the figure; one layer per model (the first unnamed), non-finite values 0.
void writeSliceExr(const PlotData& data, const std::filesystem::path& out);

}  // namespace shadelab
