#pragma once
// What the console shows of the running session, from the haptic thread: one tick's
// outcome and the loop's counters, pushed about every 20 ticks through a lock-free
// ring (HapticSinks::live). Plain data; liveSnapshotOf is noexcept and allocates nothing.
#include <cstdint>

#include "rt/tick_outcome.h"
#include "scene/metrics.h"

namespace microsim {

struct LiveSnapshot {
  double time_s = 0.0;             // the session's time
  double force_n = 0.0;            // magnitude commanded
  double tool_scene_mm[3] = {};    // the tool drawn (proxy)
  uint8_t tissue = 0;              // in contact (0: none)
  bool safe = false, paused = false, clutch = false, cut_button = false, in_fault = false;
  uint8_t fault = 0;               // IoStatus of the fault in force
  uint64_t ticks = 0, overruns = 0, fault_episodes = 0, edits = 0;
  uint32_t resets = 0;
  uint8_t tool = 0;                // the instrument in hand
  double drill_rpm = 0.0;          // the drill's speed (0: not a drill, or stopped)
  bool stalled = false;            // the drill stalled under too much force
  SessionMetrics metrics;          // the whole session so far (since the last reset for removal)
};

// The loop's running counts, beside the tick's outcome (the metrics so far are the
// loop's to add: LiveSnapshot::metrics).
struct LiveCounters {
  uint64_t ticks = 0, overruns = 0, fault_episodes = 0, edits = 0;
  uint32_t resets = 0;
  double drill_rpm = 0.0;
  bool stalled = false;
};

LiveSnapshot liveSnapshotOf(const TickOutcome& t, const LiveCounters& n) noexcept;

}  // namespace microsim
