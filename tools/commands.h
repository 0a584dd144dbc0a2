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
void addFarmCommand(CLI::App& app);

// `shadelab farm ... -- OPTIONS`: the words after "--" are render's (or bench's) options for each
// task. They are taken out of argv before CLI11 parses it (CLI11 would hand the first to SCENE);
// returns the argc that is left.
int takeFarmPassThrough(int argc, char** argv);

}  // namespace shadelab
