// microsim: the command-line entry point. Subcommands register in rt/cmd_*.cpp.
#include <cstdio>
#include <exception>

#include "devices/probe.h"
#include "rt/cli/cli_common.h"
#include "scene/error.h"

int main(int argc, char** argv) {
  using namespace microsim;
  CLI::App app{"microsim: a PC-based microsurgery simulator (LLO/DLLO volume rendering, 1 kHz haptics)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every subcommand");
  cli::Runner run;
  cli::addEncodeCommands(app, run);
  cli::addRenderCommand(app, run);
  cli::addSimCommands(app, run);
  cli::addFourDCommands(app, run);
  cli::addDeviceCommands(app, run);
  cli::addCheckCommand(app, run);
  cli::addLabelsCommand(app, run);
  cli::addResultsCommand(app, run);
  cli::addReplayCommand(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : cli::kExitBadInput;
  }
  try {
    return run ? run() : cli::kExitFailure;
  } catch (const InputError& e) {
    std::fprintf(stderr, "microsim: error: %s\n", e.what());
    return cli::kExitBadInput;
  } catch (const DeviceError& e) {
    std::fprintf(stderr, "microsim: device error: %s\n", e.what());
    return cli::kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "microsim: error: %s\n", e.what());
    return cli::kExitFailure;
  }
}
