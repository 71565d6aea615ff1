#pragma once
// One haptic tick as a session recording keeps it (rt/record/): what the tick took
// from outside (the time, the device's report as read, the console's switches, room
// in the edit ring) and what it did (tool, force, contact, the cut it sent). The
// inputs are enough to run the same tick again bit for bit (HapticLoop::step); the
// outputs let a replay check that it did. Plain data: copied through a lock-free ring
// by the haptic thread, written to HDF5 by the recorder. Units: ns, mm, mm/s, N.
#include <cstdint>

#include "rt/tick_outcome.h"

namespace microsim {

enum SessionTickFlag : uint8_t {
  kTickSafe = 1u << 0,        // the probe was in its safe state (zero force)
  kTickCutting = 1u << 1,     // the cut button was down and cutting allowed
  kTickCutSent = 1u << 2,     // a cut record was sent (cut_* hold it)
  kTickEditRoom = 1u << 3,    // input: the edit ring had room at the start of the tick
  kTickPaused = 1u << 4,      // input: the session was paused (console)
  kTickCutEnabled = 1u << 5,  // input: cutting allowed (console)
  kTickClutch = 1u << 6,      // the clutch was held
  kTickInContact = 1u << 7,   // the tool touched tissue
};

enum SessionTickEvent : uint8_t {
  kTickReset = 1u << 0,     // input: the scene went back to the session's start before this tick (console)
  kTickIrrigate = 1u << 1,  // input: the console's irrigation was on
};

struct SessionTick {
  uint64_t tick = 0;                  // 0, 1, 2, ... since the loop started
  int64_t time_ns = 0;                // since the session's start (one time base for the whole file)
  int64_t dt_ns = 0;                  // since the previous tick (the measured period)
  int32_t period_error_ns = 0;        // woke minus deadline
  int32_t work_ns = 0;                // time spent in the tick
  uint64_t device_sequence = 0;       // the device's report counter
  double reading_device_mm[3] = {};   // input: the report's position, device frame, as read
  double reading_velocity_device_mm_s[3] = {};
  double reading_orientation_device[4] = {1.0, 0.0, 0.0, 0.0};  // w, x, y, z
  double tool_scene_mm[3] = {};       // the tool drawn (proxy), scene frame
  double force_scene_n[3] = {};       // the force commanded, after clamping, scene axes
  float cut_centre_scene_mm[3] = {};  // the cut record sent (kTickCutSent)
  float cut_radius_mm = 0.0f;
  uint32_t cut_sequence = 0;
  uint32_t buttons = 0;               // input: the report's buttons (cut, clutch; footswitch through GPIO)
  uint8_t read_status = 0;            // input: IoStatus the read returned
  uint8_t fault = 0;                  // IoStatus of the fault in force (0: none)
  uint8_t tissue = 0;                 // label in contact (0: none)
  uint8_t flags = 0;                  // SessionTickFlag
  uint8_t events = 0;                 // SessionTickEvent
  uint8_t tool = 0;                   // input: the instrument in hand (the scenario's tools, 0 first)
};

// The tick as a recording keeps it, from its outcome. Haptic (or replay) thread;
// noexcept, no allocation.
SessionTick sessionTickOf(const TickOutcome& o) noexcept;

}  // namespace microsim
