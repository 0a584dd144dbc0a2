// The subcommands of the shadelab CLI; each file adds one to the app.
#pragma once

#include <CLI/CLI.hpp>

namespace shadelab {

void addRenderCommand(CLI::App& app);
void addDevicesCommand(CLI::App& app);
void addBrdfsCommand(CLI::App& app);
void addBrdfCommand(CLI::App& app);
void addBrdfPlotCommand(CLI::App& brdf);  // brdf plot, a subcommand of brdf
void addInfoCommand(CLI::App& app);
void addTestCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addMergeCommand(CLI::App& app);

}  // namespace shadelab
