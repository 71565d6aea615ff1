#include "rt/audio/instrument_synth.h"

#include <algorithm>
#include <cmath>

namespace microsim {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kHarmonics[5] = {1.0, 0.5, 0.3, 0.15, 0.08};  // a whine, richer than a sine
constexpr double kDrillLevel = 0.22, kCutLevel = 0.30, kAspLevel = 0.20, kToneLevel = 0.12;

// The coefficient of a one-pole ramp reaching 63 % in tau_s.
double rampCoeff(double tau_s, double dt) { return 1.0 - std::exp(-dt / tau_s); }

}  // namespace

InstrumentSynth::InstrumentSynth(const SynthSettings& s) noexcept : s_(s), dt_(1.0 / s.sample_rate) {
  for (Ramp* r : {&drill_amp_, &cut_amp_, &asp_amp_, &near_amp_, &force_amp_}) r->coeff = rampCoeff(0.004, dt_);
  for (Ramp* r : {&drill_hz_, &cut_colour_, &asp_hz_, &near_rate_}) r->coeff = rampCoeff(0.010, dt_);
  asp_hz_.value = 2500.0;
  cut_colour_.value = 800.0;
}

double InstrumentSynth::drillHz(const SoundParams& p) noexcept {
  return p.drill_rot_hz * std::clamp(p.drill_speed, 0.0, 1.0) * (1.0 - kLoadDroop * std::clamp(p.drill_load, 0.0, 1.0));
}

double InstrumentSynth::noise() noexcept {
  rng_ ^= rng_ << 13;
  rng_ ^= rng_ >> 17;
  rng_ ^= rng_ << 5;
  return double(rng_) * (2.0 / 4294967295.0) - 1.0;
}

void InstrumentSynth::render(const SoundParams& p, double proximity, float* out, size_t n) noexcept {
  const double speed = std::clamp(p.drill_speed, 0.0, 1.0), load = std::clamp(p.drill_load, 0.0, 1.0);
  const double hz = drillHz(p);
  const double drill_target = hz > 20.0 ? kDrillLevel * speed : 0.0;
  const double cut_target = p.cutting && speed > 0.0 ? kCutLevel * speed * (0.4 + 0.6 * load) : 0.0;
  // 800 Hz for the softest tissue up to 8 kHz for bone.
  const double colour_target = 800.0 * (1.0 + 9.0 * std::clamp(p.cut_hardness, 0.0, 1.0));
  const double occ = std::clamp(p.occlusion, 0.0, 1.0);
  const double asp_target = p.aspirator_on ? kAspLevel * (1.0 + 0.3 * occ) : 0.0;
  // Covered by tissue the hiss rises; taking up fluid it falls to a wet, lower rush.
  const double asp_hz_target = 2500.0 * (1.0 + occ) * (1.0 - 0.5 * std::clamp(p.fluid, 0.0, 1.0));
  const double near = s_.proximity_tone ? std::clamp(proximity, 0.0, 1.0) : 0.0;
  const double near_target = near > 0.0 ? kToneLevel : 0.0;
  const double force_target = s_.force_tone && p.over_limit ? kToneLevel : 0.0;
  const double nyquist = 0.45 * s_.sample_rate;
  for (size_t i = 0; i < n; ++i) {
    double y = 0.0;
    // The drill's harmonics.
    const double a = drill_amp_.step(drill_target), f = drill_hz_.step(hz);
    if (a > 1e-6) {
      for (int k = 0; k < 5; ++k) {
        const double fk = f * double(k + 1);
        if (fk >= nyquist) break;
        drill_phase_[k] = std::fmod(drill_phase_[k] + kTwoPi * fk * dt_, kTwoPi);
        y += a * kHarmonics[k] * std::sin(drill_phase_[k]);
      }
    }
    // Cutting noise: white, low-passed at the material's colour, the rumble below
    // 150 Hz taken out.
    const double ca = cut_amp_.step(cut_target), fc = cut_colour_.step(colour_target);
    const double w = noise();
    cut_lp_ += (w - cut_lp_) * (1.0 - std::exp(-kTwoPi * fc * dt_));
    cut_hp_ = 0.98 * (cut_hp_ + cut_lp_ - cut_hp_in_);
    cut_hp_in_ = cut_lp_;
    y += ca * 2.0 * cut_hp_;
    // The aspirator: a state-variable band-pass (Chamberlin) of its own noise, Q about 0.7.
    const double aa = asp_amp_.step(asp_target), fa = asp_hz_.step(asp_hz_target);
    const double g = 2.0 * std::sin(std::min(0.25, fa * dt_) * 3.141592653589793);
    const double in = noise();
    asp_low_ += g * asp_band_;
    const double high = in - asp_low_ - 1.4 * asp_band_;
    asp_band_ += g * high;
    y += aa * asp_band_;
    // Warnings.
    const double na = near_amp_.step(near_target), rate = near_rate_.step(2.0 + 8.0 * near);
    near_phase_ = std::fmod(near_phase_ + kTwoPi * s_.proximity_hz * dt_, kTwoPi);
    near_pulse_ = std::fmod(near_pulse_ + rate * dt_, 1.0);
    // Each beep's envelope is half a sine: on and off without a click.
    if (na > 1e-6) y += na * std::max(0.0, std::sin(kTwoPi * near_pulse_)) * std::sin(near_phase_);
    const double fa2 = force_amp_.step(force_target);
    force_phase_ = std::fmod(force_phase_ + kTwoPi * s_.force_hz * dt_, kTwoPi);
    force_pulse_ = std::fmod(force_pulse_ + 8.0 * dt_, 1.0);
    if (fa2 > 1e-6) y += fa2 * std::max(0.0, std::sin(kTwoPi * force_pulse_)) * std::sin(force_phase_);
    out[i] = float(std::tanh(s_.volume * y));
  }
}

}  // namespace microsim
