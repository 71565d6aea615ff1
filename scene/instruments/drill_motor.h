#pragma once
// The drill's motor, as the haptic thread steps it: spin-up and spin-down as first-order
// lags towards the running speed while the cut button or footswitch is held, a stall
// above the instrument's stall force (it restarts below 80 % of it), and the vibration
// felt in contact: the burr's rotation frequency folded by octaves into the device's
// band, at the tissue's amplitude times the burr's share and the speed. Deterministic:
// the state depends only on the inputs of each step. noexcept, no allocation.
#include <cmath>

#include "scene/instruments/instrument.h"

namespace microsim {

class DrillMotor {
 public:
  // on: the switch held; normal_force_n: the burr's pressure on the tissue; dt [s].
  void step(const InstrumentSpec& spec, bool on, double normal_force_n, double dt_s) noexcept {
    if (spec.stall_force_n > 0.0) {
      if (normal_force_n > spec.stall_force_n) stalled_ = true;
      else if (normal_force_n < 0.8 * spec.stall_force_n) stalled_ = false;
    }
    const bool drive = on && !stalled_ && spec.law == InstrumentLaw::kAbrasive;
    if (stalled_) speed_ = 0.0;  // a stalled burr stops at once
    const double tau = drive ? spec.spin_up_s : spec.spin_down_s;
    speed_ += ((drive ? 1.0 : 0.0) - speed_) * (1.0 - std::exp(-dt_s / std::max(tau, 1e-6)));
    if (speed_ < 1e-4 && !drive) speed_ = 0.0;
    const double f = vibrationHz(spec);
    phase_ = std::fmod(phase_ + 2.0 * kPi * f * dt_s, 2.0 * kPi);
  }
  void reset() noexcept { *this = DrillMotor{}; }
  double speed() const noexcept { return speed_; }  // 0..1 of the running speed
  double rpm(const InstrumentSpec& spec) const noexcept { return speed_ * spec.rpm; }
  bool stalled() const noexcept { return stalled_; }
  // The burr's surface speed [mm/s] (the sliding speed of Archard's law).
  double surfaceSpeedMmS(const InstrumentSpec& spec) const noexcept {
    return 2.0 * kPi * rpm(spec) / 60.0 * spec.tip_radius_mm;
  }
  // The rotation frequency folded into [low, high] by octaves; 0 below the band.
  double vibrationHz(const InstrumentSpec& spec) const noexcept {
    double f = rpm(spec) / 60.0;
    if (f < spec.vibration_low_hz) return 0.0;
    while (f > spec.vibration_high_hz) f *= 0.5;
    return f;
  }
  // The vibration force along the contact normal this tick [N], for a tissue of amplitude_n.
  double vibrationN(const InstrumentSpec& spec, double amplitude_n) const noexcept {
    return vibrationHz(spec) > 0.0 ? amplitude_n * spec.vibration_scale * speed_ * std::sin(phase_) : 0.0;
  }

 private:
  static constexpr double kPi = 3.14159265358979323846;
  double speed_ = 0.0, phase_ = 0.0;
  bool stalled_ = false;
};

}  // namespace microsim
