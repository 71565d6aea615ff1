#pragma once
// The integrator's bench (`microsim probe-test`): runs the chosen steps in order on an
// opened probe, and reports. The report is what a person reads (reportText) and the
// same as JSON (reportJson); calibratedConfig() writes the device config again with
// what was found. Main thread; allocates; the loop runs on its own thread per step.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "rt/bench/bench_loop.h"
#include "rt/bench/bench_steps.h"

namespace microsim::bench {

struct BenchIo {
  // Before each step: its prompt (an interactive terminal waits for Enter here).
  std::function<void(const std::string& step, const std::string& prompt)> before;
  // About ten times a second during a step: the newest sample, for live figures.
  std::function<void(const std::string& step, const Sample&)> live;
  // Every few ms during a step (a window's events: the mouse's pad).
  std::function<void()> idle;
  // After each step.
  std::function<void(const StepResult&)> after;
};

struct BenchReport {
  std::string device, probe_name, config;
  bool device_thread_fifo = false;  // the backend's device thread runs SCHED_FIFO (Probe::deviceThreadRealtime)
  std::vector<StepResult> steps;
  bool interrupted = false;
  bool passed() const noexcept;
};

// realtime: the loop thread asks for SCHED_FIFO (the command line's choice; tests in
// stepped time leave it off).
BenchReport runBench(Probe& probe, Integrator* hand, BenchContext& c, const BenchIo& io, const std::atomic<bool>& stop,
                     ClockSource& clock = MonotonicClockSource::instance(), bool realtime = false);

std::string reportText(const BenchReport& r);
nlohmann::ordered_json reportJson(const BenchReport& r, const BenchContext& c);

// The device config at config_path with the bench's findings: its "calibration" block
// (the corrections composed with what it held), "workspace_mm" the swept box, the
// Falcon's geometry.newton_mm_per_count from the force scale, and "$schema" made
// relative to out_path. The result is read back with the backend's own parser before
// it is returned. changes: what was changed, in words. Throws InputError.
std::string calibratedConfig(const std::string& config_path, const std::string& out_path, const BenchContext& c,
                             std::vector<std::string>* changes);

}  // namespace microsim::bench
