#pragma once
// The integrator at the bench where there is no person: an emulated hand on an
// emulated device, doing what each prompt asks (hold, move along an axis, sweep to the
// limits, hold lightly, let go, hang a known mass). A person at a real device, or a
// recording made of one, does the same from the prompt; for those there is no
// Integrator. act() runs on the bench loop's thread before each read: bounded, no
// allocation (the Falcon emulator's grip is set under its own mutex: the emulated
// world's side of the USB cable, not the haptic side).
#include <glm/glm.hpp>

#include "devices/falcon_kinematics.h"
#include "devices/lockfree/latest_value.h"
#include "devices/sim_probe.h"
#include "rt/bench/bench_plan.h"

namespace microsim {
class FalconEmulator;
}

namespace microsim::bench {

class Integrator {
 public:
  virtual ~Integrator() = default;
  // The box the hand can reach: the device's mechanical limits, which the sweep finds.
  virtual void limits(glm::dvec3& lo_mm, glm::dvec3& hi_mm) const noexcept = 0;
  // The hand does `a` at t_s into a phase of len_s seconds.
  virtual void act(const HandAction& a, double t_s, double len_s, int64_t now_ns) noexcept = 0;
};

// Where the hand is at t of a phase of len, and how fast it moves [mm, mm/s].
void handTarget(const HandAction& a, double t_s, double len_s, glm::dvec3& at_mm, glm::dvec3& velocity_mm_s) noexcept;
// The buttons the hand presses at t: each bit of press_buttons in turn, in equal parts
// of the phase with a gap between.
uint32_t handButtons(const HandAction& a, double t_s, double len_s) noexcept;

// The simulated probe's hand (SimProbe::steer), its handle's mass from the probe script.
class SimIntegrator final : public Integrator {
 public:
  // hand_damping: the hand's own damper [N s/mm] (the probe script's hand block).
  SimIntegrator(SimProbe& probe, glm::dvec3 lo_mm, glm::dvec3 hi_mm, double hand_damping_n_s_per_mm);
  void limits(glm::dvec3& lo, glm::dvec3& hi) const noexcept override { lo = lo_, hi = hi_; }
  void act(const HandAction& a, double t_s, double len_s, int64_t now_ns) noexcept override;

 private:
  LatestValue<SimHandTarget> target_;
  glm::dvec3 lo_, hi_;
  double damping_;
};

// A hand on the emulated Falcon's grip: the grip is a mass (the handle and linkage,
// with its weight) with the motors' friction, pushed by the force the firmware's motor
// commands make through the linkage as built (the published figures, whatever the
// config says) and by the hand's spring and damper, within the arms' end stops. Integrated in 0.1 ms steps between
// ticks, the motors' force held over each (the amplifier's zero-order hold).
class FalconIntegrator final : public Integrator {
 public:
  struct Handle {
    double mass_kg = 0.1;                  // grip and linkage moved
    double stop_mm = 5.0;                  // the arms' end stops, this far past the reach
    double friction_n_s_per_mm = 0.002;    // viscous: the motors' and capstans'
    double hand_damping_n_s_per_mm = 0.003;
    glm::dvec3 up{0.0, 1.0, 0.0};          // the Falcon's frame: y up
  };
  FalconIntegrator(FalconEmulator& emu, glm::dvec3 start_mm, glm::dvec3 lo_mm, glm::dvec3 hi_mm, Handle h);
  FalconIntegrator(FalconEmulator& emu, glm::dvec3 start_mm, glm::dvec3 lo_mm, glm::dvec3 hi_mm)
      : FalconIntegrator(emu, start_mm, lo_mm, hi_mm, Handle{}) {}
  void limits(glm::dvec3& lo, glm::dvec3& hi) const noexcept override { lo = lo_, hi = hi_; }
  void act(const HandAction& a, double t_s, double len_s, int64_t now_ns) noexcept override;
  // The force the motors make at the grip now [N] (the published linkage).
  glm::dvec3 motorForce() const noexcept;

 private:
  FalconEmulator& emu_;
  falcon::Geometry truth_;
  Handle h_;
  glm::dvec3 x_, v_{0.0}, lo_, hi_;
  int64_t last_ns_ = -1;
};

}  // namespace microsim::bench
