#pragma once
// The probe bench's 1 kHz loop: for each tick of a step's phases, the emulated hand
// acts (where there is one), the probe is read, the phase's force law is evaluated,
// capped and written, and one Sample is kept. A device fault, a disconnect or a
// timeout puts the probe in its safe state that same tick, as in `run`; so does the
// handle leaving its workspace by more than kWorkspaceMarginMm, and a stop request
// (Ctrl+C). The loop runs on its own thread; run() waits for it on the caller's.
//
// After start the loop thread does not allocate (the samples are reserved before it
// starts), takes no lock of its own and bounds every call (a stability rung's check
// reads at most its own samples).
#include <atomic>
#include <functional>
#include <vector>

#include "devices/lockfree/latest_value.h"
#include "devices/probe.h"
#include "rt/bench/bench_plan.h"
#include "rt/bench/integrator.h"
#include "rt/periodic.h"

namespace microsim::bench {

inline constexpr double kWorkspaceMarginMm = 20.0;

struct StepRun {
  std::vector<Sample> samples;
  std::vector<Phase> phases;
  int stopped_at_phase = -1;  // a stability rung that oscillated (its index); -1: all ran
  bool interrupted = false;   // a stop request ended it
  uint64_t skipped_deadlines = 0;
  int rerun_rungs = 0;  // stability rungs that oscillated after a stall (the loop's or the readings') and were run again
  int confirmed_rungs = 0;  // stability rungs that oscillated undisturbed and were run once more to confirm it
};

// A stability rung that oscillated after the loop stalled (a tick more than 4 ms after
// the one before, or a reading more than 4 ms after the last: the force was held that
// long, which no device sees at 1 kHz) is run again, at most this many times in a step;
// after that it is judged as it ran.
inline constexpr int kMaxRungReruns = 3;
// A rung that oscillated undisturbed is run once more, and the wall is judged unstable
// there only if it oscillates again: one knock (a hand's, or a host's that neither
// stall test saw) does not set the device's limit. At most this many in a step.
inline constexpr int kMaxRungConfirmations = 2;

class BenchLoop {
 public:
  // cap_n: the bench's own force cap (the device's is applied too). hand: nullptr for a
  // person or a recording. clock: the monotonic clock, or a stepped one in tests.
  // realtime: the loop thread asks for SCHED_FIFO (as the haptic thread does, without
  // mlockall), where the system grants it.
  BenchLoop(Probe& probe, Integrator* hand, double cap_n, ClockSource& clock = MonotonicClockSource::instance(),
            bool realtime = false);
  // Runs the phases (main thread: blocks until they end). live(sample) is called on the
  // caller's thread about every 100 ms with the newest sample, for the live figures;
  // idle() every few ms (a window's events).
  StepRun run(const std::vector<Phase>& phases, const std::atomic<bool>& stop, const std::function<void(const Sample&)>& live = {},
              const std::function<void()>& idle = {});

 private:
  void loop(StepRun& r, const std::atomic<bool>& stop) noexcept;
  glm::dvec3 force(const ForceLaw& law, const ProbeState& s, double t_in_phase_s) noexcept;
  Probe& probe_;
  Integrator* hand_;
  double cap_n_;
  ClockSource& clock_;
  bool realtime_;
  LatestValue<Sample> latest_;
  std::atomic<bool> done_{false};
  glm::dvec3 velocity_{0.0}, last_pos_{0.0};
  int64_t last_fresh_ns_ = -1;
};

// Whether the handle oscillated along axis over samples [first, end): the peak to peak
// of each of its last two quarters above threshold_mm, the last at least 0.9 times the
// third's (not dying away) and above the second's (growing), or the last above 50 times
// threshold_mm however it goes (bounded only by the force cap).
// A stable wall's ringing after a tap, a change of stiffness or a jolt dies away.
bool oscillating(const std::vector<Sample>& s, size_t first, size_t end, int axis, double threshold_mm) noexcept;

}  // namespace microsim::bench
