#pragma once
// The instruments' sound, synthesised from their state (rt/sound_params.h), as the
// drilling simulators do it (FIVRS: a pitch that falls with the force; CardinalSim:
// spin-up and spin-down; cutting noise whose colour follows the material):
// - the drill: harmonics of the burr's rotation (1 kHz at 60,000 rpm), following its
//   spin-up and spin-down, the pitch falling under load as a DC motor's speed falls
//   with its torque (down to 1 - kLoadDroop at the stall force);
// - cutting noise: broadband, brighter the harder the material (bone against soft
//   tissue), louder with the pressure;
// - the aspirator: a broad hiss, its pitch rising an octave as tissue covers its mouth;
// - warning tones: beeps quickening as the tip nears the vessel, a pulsed tone while a
//   force is over the tissue's limit; each can be switched off.
// Every level and frequency is ramped per sample (a few ms), so a change never clicks.
// Audio thread (or offline); render() is noexcept, allocation-free and deterministic.
#include <cstddef>
#include <cstdint>

#include "rt/sound_params.h"

namespace microsim {

struct SynthSettings {
  double sample_rate = 48000.0;  // [Hz]
  double volume = 0.8;           // 0..1 of full scale
  bool proximity_tone = true;
  double proximity_hz = 880.0;
  bool force_tone = true;
  double force_hz = 1320.0;
};

class InstrumentSynth {
 public:
  static constexpr double kLoadDroop = 0.25;  // the pitch at the stall force, below no load

  explicit InstrumentSynth(const SynthSettings& s) noexcept;
  // n samples in [-1, 1] towards `p`; proximity: 0 (beyond the warning distance) .. 1
  // (at the vessel).
  void render(const SoundParams& p, double proximity, float* out, size_t n) noexcept;
  // The drill's fundamental for these parameters [Hz] (0 when it is still).
  static double drillHz(const SoundParams& p) noexcept;

 private:
  struct Ramp {
    double value = 0.0, coeff = 0.0;
    double step(double target) noexcept { return value += (target - value) * coeff; }
  };
  double noise() noexcept;
  SynthSettings s_;
  double dt_;
  Ramp drill_amp_, drill_hz_, cut_amp_, cut_colour_, asp_amp_, asp_hz_, near_amp_, near_rate_, force_amp_;
  double drill_phase_[5] = {};
  double cut_lp_ = 0.0, cut_hp_ = 0.0, cut_hp_in_ = 0.0;
  double asp_low_ = 0.0, asp_band_ = 0.0;  // state-variable band-pass
  double near_phase_ = 0.0, near_pulse_ = 0.0, force_phase_ = 0.0, force_pulse_ = 0.0;
  uint32_t rng_ = 0x9e3779b9u;
};

}  // namespace microsim
