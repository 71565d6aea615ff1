#include "rt/bench/integrator.h"

#include <algorithm>
#include <cmath>

#include "devices/falcon_emulator.h"

namespace microsim::bench {

namespace {
constexpr double kG = 9.81;  // [m/s^2]

double smooth(double u) noexcept {  // 0..1 with zero slope at both ends
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}
double smoothSlope(double u) noexcept { return u <= 0.0 || u >= 1.0 ? 0.0 : 6.0 * u * (1.0 - u); }
}  // namespace

void handTarget(const HandAction& a, double t, double len, glm::dvec3& at, glm::dvec3& vel) noexcept {
  vel = glm::dvec3(0.0);
  switch (a.kind) {
    case HandAction::kHold:
    case HandAction::kLetGo: at = a.to_mm; return;
    case HandAction::kMove: {
      const double u = len > 0.0 ? t / len : 1.0;
      at = glm::mix(a.from_mm, a.to_mm, smooth(u));
      if (len > 0.0) vel = (a.to_mm - a.from_mm) * (smoothSlope(u) / len);
      return;
    }
    case HandAction::kSweep: {
      // Out to each face's middle and back to the centre: 12 legs.
      const glm::dvec3 c = 0.5 * (a.box_min_mm + a.box_max_mm);
      const double leg = len / 12.0;
      const int k = std::clamp(int(t / leg), 0, 11);
      const int axis = k / 4, out = (k / 2) % 2;  // legs: +a out, back, -a out, back
      glm::dvec3 face = c;
      face[axis] = out == 0 ? a.box_max_mm[axis] : a.box_min_mm[axis];
      const bool going = k % 2 == 0;
      const double u = (t - k * leg) / leg;
      const glm::dvec3 from = going ? c : face, to = going ? face : c;
      at = glm::mix(from, to, smooth(u));
      vel = (to - from) * (smoothSlope(u) / leg);
      return;
    }
  }
  at = a.to_mm;
}

uint32_t handButtons(const HandAction& a, double t, double len) noexcept {
  int n = 0;
  for (uint32_t m = a.press_buttons; m; m &= m - 1) ++n;
  if (n == 0 || len <= 0.0) return 0;
  const double part = len / n;
  const int i = std::clamp(int(t / part), 0, n - 1);
  const double u = (t - i * part) / part;
  if (u < 0.25 || u > 0.75) return 0;  // released between presses
  uint32_t m = a.press_buttons;
  for (int k = 0; k < i; ++k) m &= m - 1;
  return m & ~(m - 1);
}

SimIntegrator::SimIntegrator(SimProbe& probe, glm::dvec3 lo, glm::dvec3 hi, double damping) : lo_(lo), hi_(hi), damping_(damping) {
  SimHandTarget t;
  t.position_mm = 0.5 * (lo + hi);
  t.damping_n_s_per_mm = damping;
  target_.publish(t);
  probe.steer(&target_, lo, hi);
}

void SimIntegrator::act(const HandAction& a, double t, double len, int64_t) noexcept {
  SimHandTarget s;
  handTarget(a, t, len, s.position_mm, s.velocity_mm_s);
  s.grip_n_per_mm = a.kind == HandAction::kLetGo ? 0.0 : a.grip_n_per_mm;
  s.damping_n_s_per_mm = a.kind == HandAction::kLetGo ? 0.0 : damping_;
  s.load_n = a.load_n;
  s.buttons = handButtons(a, t, len);
  target_.publish(s);
}

FalconIntegrator::FalconIntegrator(FalconEmulator& emu, glm::dvec3 start, glm::dvec3 lo, glm::dvec3 hi, Handle h)
    : emu_(emu), h_(h), x_(start), lo_(lo), hi_(hi) {
  emu_.setGrip(x_);
}

glm::dvec3 FalconIntegrator::motorForce() const noexcept {
  const falcon::Command c = emu_.lastCommand();
  glm::dvec3 theta;
  if (!falcon::inverse(truth_, x_, theta)) return glm::dvec3(0.0);
  // tau = J^T F: J^T's columns are the torques of unit forces; F = (J^T)^-1 tau.
  glm::dmat3 jt(0.0);
  for (int i = 0; i < 3; ++i) {
    glm::dvec3 e(0.0), tau;
    e[i] = 1.0;
    if (!falcon::torquesForForce(truth_, theta, x_, e, tau)) return glm::dvec3(0.0);
    jt[i] = tau;
  }
  if (std::abs(glm::determinant(jt)) < 1e-12) return glm::dvec3(0.0);
  const glm::dvec3 tau = glm::dvec3(c.motor[0], c.motor[1], c.motor[2]) * truth_.newton_mm_per_count;
  return glm::inverse(jt) * tau;
}

void FalconIntegrator::act(const HandAction& a, double t, double len, int64_t now_ns) noexcept {
  glm::dvec3 target, target_v;
  handTarget(a, t, len, target, target_v);
  if (last_ns_ >= 0) {
    const double span = std::min(double(now_ns - last_ns_) * 1e-9, 0.05);
    const int n = std::max(1, int(std::ceil(span / 1e-4)));
    const double dt = span / n;
    const glm::dvec3 motor = motorForce();
    const double grip = a.kind == HandAction::kLetGo ? 0.0 : a.grip_n_per_mm;
    const double hand_b = a.kind == HandAction::kLetGo ? 0.0 : h_.hand_damping_n_s_per_mm;
    const glm::dvec3 weight = -h_.up * (h_.mass_kg * kG);
    for (int i = 0; i < n; ++i) {
      const glm::dvec3 f = motor + weight + a.load_n + grip * (target - x_) + hand_b * (target_v - v_) - h_.friction_n_s_per_mm * v_;
      v_ += f / h_.mass_kg * 1000.0 * dt;
      x_ += v_ * dt;
      for (int k = 0; k < 3; ++k) {  // an end stop takes the motion into it
        const double lo = lo_[k] - h_.stop_mm, hi = hi_[k] + h_.stop_mm;
        if (x_[k] < lo || x_[k] > hi) {
          x_[k] = std::clamp(x_[k], lo, hi);
          v_[k] = 0.0;
        }
      }
    }
  } else {
    x_ = target;
  }
  last_ns_ = now_ns;
  emu_.setGrip(x_, uint8_t(handButtons(a, t, len) & 0xf));
}

}  // namespace microsim::bench
