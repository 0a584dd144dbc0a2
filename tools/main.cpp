// shadelab: render, compare, evaluate and benchmark lighting models on any Vulkan device.
// Exit codes: 0 success, 1 runtime failure, 2 usage error.
#include <malloc.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "commands.h"
#include "error.h"
#include "shadelab/version.h"
#include "vk/context.h"
#include "vk/fatal_signal.h"

int main(int argc, char** argv)
{
  // lavapipe allocates large per-frame buffers: keep glibc from handing them back to the kernel and
  // faulting them in again every frame (docs/bench.md, "Reading results from lavapipe").
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  shadelab::installFatalSignalReport();

  CLI::App app{"shadelab: flat, Gouraud and Phong shading of every lighting model, on any Vulkan device", "shadelab"};
  app.set_version_flag("--version", std::string("shadelab ") + SHADELAB_VERSION + " (" + SHADELAB_GIT_HASH + ")");
  app.require_subcommand(1);
  shadelab::addRenderCommand(app);
  shadelab::addDevicesCommand(app);
  shadelab::addBrdfsCommand(app);
  shadelab::addBrdfCommand(app);
  shadelab::addInfoCommand(app);
  shadelab::addTestCommand(app);
  shadelab::addBenchCommand(app);
  shadelab::addMergeCommand(app);
  shadelab::addFarmCommand(app);
  // CLI11 would say only "A subcommand is required" for a mistyped one.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->check_name(argv[1]);
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "shadelab: unknown subcommand '%s'; the subcommands are %s\nRun with --help for usage.\n", argv[1],
                   names.c_str());
      return 2;
    }
  }
  argc = shadelab::takeFarmPassThrough(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "shadelab: %s\nRun with --help for usage.\n", e.what());
    return 2;
  } catch (const shadelab::UsageError& e) {
    std::fprintf(stderr, "shadelab: %s\n", e.what());
    return 2;
  } catch (const shadelab::Error& e) {
    std::fprintf(stderr, "shadelab: %s\n", e.what());
    return 1;
  } catch (const vk::SystemError& e) {
    std::fprintf(stderr, "shadelab: Vulkan error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shadelab: %s\n", e.what());
    return 1;
  }
  // Printed output (brdf eval's CSV, tables) is an output too: a full disk or a closed pipe fails the run.
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "shadelab: cannot write to standard output: %s\n", std::strerror(errno));
    return 1;
  }
  return 0;
}
