#include "rt/tool_display.h"

namespace microsim {

ToolState toolStateOf(const TickOutcome& t) noexcept {
  ToolState ts;
  for (int a = 0; a < 3; ++a) {
    ts.tool_scene_mm[a] = t.tool_scene_mm[a];
    ts.device_scene_mm[a] = t.device_scene_mm[a];
    ts.force_scene_n[a] = t.force_scene_n[a];
    ts.axis_scene[a] = t.axis_scene[a];
  }
  ts.tick = t.tick;
  ts.time_ns = t.in->now_ns;
  ts.buttons = t.buttons;
  ts.safe = t.safe ? 1 : 0;
  ts.fault = t.last_fault;
  ts.pool_full = t.pool_full ? 1 : 0;
  ts.in_contact = t.in_contact ? 1 : 0;
  ts.tool = t.tool;
  return ts;
}

}  // namespace microsim
