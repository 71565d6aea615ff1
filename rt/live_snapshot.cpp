#include "rt/live_snapshot.h"

namespace microsim {

LiveSnapshot liveSnapshotOf(const TickOutcome& t, const LiveCounters& n) noexcept {
  LiveSnapshot s;
  s.time_s = double(t.session_ns) * 1e-9;
  s.force_n = glm::length(t.force_scene_n);
  for (int a = 0; a < 3; ++a) s.tool_scene_mm[a] = t.tool_scene_mm[a];
  s.tissue = t.tissue;
  s.safe = t.safe;
  s.paused = t.paused;
  s.clutch = t.clutch;
  s.cut_button = t.cut_button;
  s.in_fault = t.in_fault;
  s.fault = t.faultInForce();
  s.ticks = n.ticks;
  s.overruns = n.overruns;
  s.fault_episodes = n.fault_episodes;
  s.edits = n.edits;
  s.resets = n.resets;
  s.tool = t.tool;
  s.drill_rpm = n.drill_rpm;
  s.stalled = n.stalled;
  return s;
}

}  // namespace microsim
