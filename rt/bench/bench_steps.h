#pragma once
// The bench's six steps: what each asks of the integrator (its prompt), the phases the
// loop runs for it, and what its samples show: figures, and failures that name the
// axis or the figure that is wrong. Main thread; allocates.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "devices/calibration.h"
#include "devices/probe.h"
#include "rt/bench/bench_loop.h"
#include "rt/bench/bench_settings.h"

namespace microsim::bench {

struct StepResult {
  enum Outcome { kPassed, kFailed, kSkipped } outcome = kPassed;
  std::string name;
  std::vector<std::string> failures;  // each names the axis or figure and what it should be
  std::vector<std::string> notes;     // the figures in words, and why a step was skipped
  nlohmann::ordered_json figures = nlohmann::ordered_json::object();
};

// What the steps share as the bench goes on.
struct BenchContext {
  BenchSettings settings;
  ProbeCapabilities caps;  // the probe's, as opened (its config's calibration applied)
  const Integrator* hand = nullptr;
  std::string backend;           // sim, mouse, hid, usb, falcon
  bool rate_mode = false;        // a HID device whose axes give a rate (a SpaceMouse): no scale check
  double newton_mm_per_count = 0.0;  // falcon: the config's motor scale
  glm::dvec3 centre_mm{0.0};  // the workspace's centre: the config's, then the swept one
  // Found: corrections to the config's calibration (multiply into it).
  glm::dvec3 axis_sign{1.0}, axis_scale{1.0}, force_sign{1.0};
  bool axes_checked = false, axes_ok = false, force_direction_checked = false, force_direction_ok = false;
  bool swapped = false;          // an axis showed on another: no calibration can fix it
  bool workspace_measured = false;
  glm::dvec3 workspace_min_mm{0.0}, workspace_max_mm{0.0};
  double force_ratio = 0.0;      // rendered / commanded (0: not measured)
  double stable_k_n_per_mm = 0.0;
  bool stability_measured = false;
  bool faulted = false;          // the device faulted or disconnected during a step
  bool rest_known = false;       // where the handle rests, held still (the reports step)
  glm::dvec3 rest_mm{0.0};
};

std::string stepPrompt(const std::string& step, const BenchContext& c);
// Empty when the step cannot run on this device (reason in why).
std::vector<Phase> planStep(const std::string& step, const BenchContext& c, std::string& why);
StepResult analyseStep(const std::string& step, const StepRun& run, BenchContext& c);
// The stiffness ladder of the stability step [N/mm].
std::vector<double> stiffnessLadder(const BenchContext& c);

}  // namespace microsim::bench
