#pragma once
// Shared pieces of the microsim subcommands. Setup/main thread only.
#include <CLI/CLI.hpp>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "rt/sim/view_setup.h"
#include "scene/llo.h"
#include "scene/volume_source.h"

namespace microsim::cli {

// Exit codes: 0 success, 1 runtime failure, 2 bad input or usage.
inline constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2;

// Each subcommand registers itself and sets `run` to its body.
using Runner = std::function<int()>;
void addEncodeCommands(CLI::App& app, Runner& run);
void addRenderCommand(CLI::App& app, Runner& run);
void addSimCommands(CLI::App& app, Runner& run);
void addFourDCommands(CLI::App& app, Runner& run);
void addDeviceCommands(CLI::App& app, Runner& run);
void addCheckCommand(CLI::App& app, Runner& run);
void addLabelsCommand(CLI::App& app, Runner& run);
void addResultsCommand(CLI::App& app, Runner& run);
void addReplayCommand(CLI::App& app, Runner& run);
void addProbeTestCommand(CLI::App& app, Runner& run);

// Options that name a volume, shared by encode and render.
struct VolumeArgs {
  std::string input;
  std::string labels, brain_mask, tumour, window;
  size_t min_island_voxels = 27;
  void add(CLI::App* cmd);
  SourceOptions options() const;
};

// The camera, transfer-function and atlas options shared by render and play.
void addViewOptions(CLI::App* cmd, ViewArgs& view);

// Loads an .llo file, or encodes any other volume argument with `params`.
// --texture-budget MB (1..1048576; 0 when not given: the default).
void addTextureBudgetOption(CLI::App* c, double& mb);
Llo loadOrEncode(const VolumeArgs& v, const LloParams& params, size_t spare_nodes = 0, size_t spare_bricks = 0);

double msSince(std::chrono::steady_clock::time_point t0);
// The q-quantile (0..1) of v by the nearest rank below; 0 for none. Allocates a copy.
double percentile(std::vector<double> v, double q);

}  // namespace microsim::cli
