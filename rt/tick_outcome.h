#pragma once
// One haptic tick, once: what it took (TickInput) and what it did (TickOutcome).
// HapticLoop::step() fills one TickOutcome a tick; each consumer derives its own view
// of it in its own file: the black box (rt/blackbox.h), the metrics (rt/tick_metrics.h),
// the recording (rt/session_tick.h), the console (rt/live_snapshot.h) and the tool the
// views draw (rt/tool_display.h). Each field names its frame: *_device_* is the
// device's own frame as it reported, *_scene_* the scan's frame the tool moves in
// (the device mapped by its scale, offset and the clutch); forces are along the scene's
// axes, which the device's share. Plain data; units: ns, mm, mm/s, N.
#include <cstdint>

#include <glm/glm.hpp>

#include "devices/probe.h"
#include "scene/cutting.h"

namespace microsim {

// What a tick takes from outside the step: its time, the device's report as read,
// and the switches other threads set. A recording keeps it (SessionTick), so that a
// replay runs the same steps on the same inputs and ends bit for bit where the
// session did.
struct TickInput {
  int64_t now_ns = 0, dt_ns = 0, period_error_ns = 0;  // CLOCK_MONOTONIC at wake-up; since the last; woke minus deadline
  IoStatus read_status = IoStatus::kNoData;
  ProbeState reading;      // valid when read_status is kOk; device frame, as read
  bool paused = false;     // console: the probe held safe, no contact, no cut
  bool cut_enabled = true;
  bool edit_room = true;   // the edit ring had room (a cut is never made that cannot be sent)
  bool reset = false;      // console: put the scene back to the session's start first
  uint8_t tool = 0;        // the instrument in hand (HapticConfig's tools; T changes it)
  bool irrigate = false;   // console: the rinse runs (as the irrigation pedal, kButtonIrrigate, does)
};

struct TickOutcome {
  const TickInput* in = nullptr;  // what the tick took
  uint64_t tick = 0;              // 0, 1, 2, ... since the loop started
  int64_t session_ns = 0;         // in.now_ns since the session's start
  int32_t period_error_ns = 0;    // in.period_error_ns, clamped to 32 bits
  int32_t work_ns = 0;            // time spent in the tick, up to the views
  IoStatus io_status = IoStatus::kNoData;  // the read as the loop took it (a long silence is a timeout)
  glm::dvec3 device_scene_mm{0.0};  // the device mapped into the scene (scale, offset, clutch)
  glm::dvec3 tool_scene_mm{0.0};    // the tool drawn: the proxy; where it stopped under the clutch; the device when safe
  glm::dvec3 axis_scene{0.0, 0.0, 1.0};  // the shaft's direction, tip to handle
  glm::dvec3 force_scene_n{0.0};    // the force commanded, after the ramp and the device's clamp
  glm::dvec3 contact_force_scene_n{0.0};  // the contact's force before the clamp (what a device without force is measured by)
  bool device_has_force = true;     // the device renders force (else the metrics take the contact's)
  uint32_t buttons = 0;             // as the loop took them (the clutch and cut buttons; the panel's pedals)
  bool safe = false, fault_began = false, in_fault = false, clutch = false, paused = false;
  bool in_contact = false, cut_button = false, cutting = false, cut_sent = false, pool_full = false;
  uint8_t tissue = 0;  // label in contact (0: none)
  uint8_t last_fault = 0;  // IoStatus of the last fault, in force or not
  uint8_t tool = 0;    // the instrument in hand
  CutRecord cut;       // the record sent (cut_sent)
  // IoStatus of the fault in force (0: none).
  uint8_t faultInForce() const noexcept { return in_fault ? last_fault : 0; }
};

}  // namespace microsim
