#include "rt/session_tick.h"

namespace microsim {

SessionTick sessionTickOf(const TickOutcome& o) noexcept {
  const TickInput& in = *o.in;
  SessionTick t;
  t.tick = o.tick;
  t.time_ns = o.session_ns;
  t.dt_ns = in.dt_ns;
  t.period_error_ns = o.period_error_ns;
  t.work_ns = o.work_ns;
  t.device_sequence = in.reading.sequence;
  for (int a = 0; a < 3; ++a) {
    t.reading_device_mm[a] = in.reading.position_mm[a];
    t.reading_velocity_device_mm_s[a] = in.reading.velocity_mm_s[a];
    t.tool_scene_mm[a] = o.tool_scene_mm[a];
    t.force_scene_n[a] = o.force_scene_n[a];
    t.cut_centre_scene_mm[a] = o.cut_sent ? o.cut.centre_mm[a] : 0.0f;
  }
  t.reading_orientation_device[0] = in.reading.orientation.w;
  t.reading_orientation_device[1] = in.reading.orientation.x;
  t.reading_orientation_device[2] = in.reading.orientation.y;
  t.reading_orientation_device[3] = in.reading.orientation.z;
  t.cut_radius_mm = o.cut_sent ? o.cut.radius_mm : 0.0f;
  t.cut_sequence = o.cut_sent ? o.cut.sequence : 0;
  t.buttons = in.reading.buttons;
  t.read_status = uint8_t(in.read_status);
  t.fault = o.faultInForce();
  t.tissue = o.tissue;
  t.flags = uint8_t((o.safe ? kTickSafe : 0) | (o.cutting ? kTickCutting : 0) | (o.cut_sent ? kTickCutSent : 0) |
                    (in.edit_room ? kTickEditRoom : 0) | (in.paused ? kTickPaused : 0) | (in.cut_enabled ? kTickCutEnabled : 0) |
                    (o.clutch ? kTickClutch : 0) | (o.in_contact ? kTickInContact : 0));
  t.events = uint8_t((in.reset ? kTickReset : 0) | (in.irrigate ? kTickIrrigate : 0));
  t.tool = in.tool;
  return t;
}

}  // namespace microsim
