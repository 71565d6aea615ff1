#pragma once
// The probe bench's vocabulary (microsim probe-test): a step is a list of phases; in
// each phase the bench's loop renders one force law and, where the device is emulated,
// its integrator's hand does one thing. The loop records one Sample a tick. Plain
// data, no threads.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "devices/probe.h"

namespace microsim::bench {

// The force the loop renders in a phase (device frame, N and mm).
struct ForceLaw {
  enum Kind : uint8_t { kNone, kConstant, kSpring, kWall } kind = kNone;
  glm::dvec3 force_n{0.0};       // kConstant
  glm::dvec3 centre_mm{0.0};     // kSpring: its rest point; kWall: a point on the wall
  double k_n_per_mm = 0.0;       // kSpring, kWall
  double damping_n_s_per_mm = 0.0;  // kSpring: a virtual damper, so a hung mass settles
  int axis = 2;                  // kWall: the wall's normal axis
  double side = 1.0;             // kWall: the handle is pushed back towards -side (it presses along +side)
  // kWall: a tap at the phase's start, pressing along side this hard for this long, so
  // the handle rings: a stable wall's ringing dies away, an unstable one's grows.
  double tap_n = 0.0, tap_s = 0.0;
};

// What the integrator's hand does in a phase, where the bench emulates one (a device
// with no person at it: the simulated probe, the Falcon emulator). A person or a
// recording does the same from the prompt.
struct HandAction {
  enum Kind : uint8_t { kHold, kMove, kLetGo, kSweep } kind = kHold;
  glm::dvec3 from_mm{0.0}, to_mm{0.0};  // kHold: to_mm; kMove: from -> to over the phase
  glm::dvec3 box_min_mm{0.0}, box_max_mm{0.0};  // kSweep: to each of the box's faces and back
  double grip_n_per_mm = 0.5;           // how firmly (0.1: lightly)
  glm::dvec3 load_n{0.0};               // a known weight hung on the handle
  uint32_t press_buttons = 0;           // each of these in turn (the device's own button bits)
};

struct Phase {
  double seconds = 1.0;
  ForceLaw law;
  HandAction hand;
  // Stability rungs: at the phase's end, if the handle oscillated along the law's axis
  // (bench_loop.h's oscillating(), oscillation_mm its threshold), the step's later
  // phases are skipped with the force off. A rung a device fault fell in (its zeroed
  // force jolts the handle) is not judged.
  bool stop_if_oscillating = false;
  double oscillation_mm = 0.03;  // below this the motion is the sensor's noise, not an oscillation
};

struct Sample {
  float t_s = 0.0f;         // since the step began
  uint16_t phase = 0;
  IoStatus status = IoStatus::kOk;
  bool fresh = false;       // a new report this tick (the sequence advanced)
  uint32_t buttons = 0;
  glm::dvec3 position_mm{0.0};
  glm::dvec3 force_n{0.0};  // as sent, after the caps
  int64_t now_ns = 0;
};

}  // namespace microsim::bench
