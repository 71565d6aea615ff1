// microsim: the command-line entry point. Subcommands register in rt/cmd_*.cpp.
#include <cstdio>
#include <exception>

#include "devices/probe.h"
#include "rt/cli/cli_common.h"
#include "rt/sim/config_dir.h"
#include "scene/error.h"
#include "scene/input_limits.h"

int main(int argc, char** argv) {
  using namespace microsim;
  CLI::App app{"microsim: a PC-based microsurgery simulator (LLO/DLLO volume rendering, 1 kHz haptics)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every subcommand");
  // What a file may make the program do (scene/input_limits.h): given before or after
  // the subcommand, they apply to every file it reads.
  std::string max_memory;
  bool outside_paths = false;
  app.fallthrough(true);
  app.add_option("--max-memory", max_memory,
                 "the memory budget for what any file may make the program allocate: 4G, 512M or MiB "
                 "(default: half the machine's memory, 1..16 GiB)");
  std::string config_dir;
  app.add_option("--config-dir", config_dir,
                 "the config folder (scenarios, tissues, transfer functions, devices); default: $MICROSIM_CONFIG, "
                 "else <bin>/../share/microsim/config beside the binary");
  app.add_flag("--allow-outside-paths", outside_paths,
               "let a path inside a file (a raw sidecar's, a recording's) be absolute or leave its folder");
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
  cli::addProbeTestCommand(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : cli::kExitBadInput;
  }
  try {
    if (!max_memory.empty()) setMemoryBudget(parseMemorySize(max_memory, "--max-memory"));
    setOutsidePathsAllowed(outside_paths);
    if (!config_dir.empty()) setConfigDir(config_dir);
    (void)configDir();  // a MICROSIM_CONFIG that is not a folder stops here, named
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
