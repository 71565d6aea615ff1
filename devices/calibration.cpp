#include "devices/calibration.h"

#include <algorithm>
#include <cmath>

namespace microsim {

namespace {

glm::dvec3 signs(const cfg::Object& o, std::string_view key) {
  if (!o.has(key)) return glm::dvec3(1.0);
  const std::vector<double> v = o.numbers(key, 3, -1.0, 1.0, "[sx, sy, sz], each 1 or -1");
  for (double s : v)
    if (s != 1.0 && s != -1.0) o.fail(key, "each sign must be 1 or -1");
  return {v[0], v[1], v[2]};
}

}  // namespace

ProbeCalibration parseCalibration(const cfg::Object& top) {
  ProbeCalibration c;
  if (!top.has("calibration")) return c;
  const cfg::Object o = top.child("calibration", kCalibrationKeys);
  c.axis_sign = signs(o, "axis_sign");
  c.force_sign = signs(o, "force_sign");
  if (o.has("axis_scale")) {
    const std::vector<double> v = o.numbers("axis_scale", 3, 0.01, 100.0, "[kx, ky, kz]");
    c.axis_scale = {v[0], v[1], v[2]};
  }
  c.force_scale = o.number("force_scale", 0.01, 100.0, 1.0);
  c.stable_stiffness_n_per_mm = o.number("stable_stiffness_n_per_mm", 0.0, 1000.0, 0.0);
  return c;
}

CalibratedProbe::CalibratedProbe(std::unique_ptr<Probe> inner, const ProbeCalibration& c) : inner_(std::move(inner)), c_(c) {
  mapCapabilities();
}

void CalibratedProbe::mapCapabilities() {
  caps_ = inner_->capabilities();
  const glm::dvec3 k = c_.axis_sign * c_.axis_scale;
  const glm::dvec3 a = k * caps_.workspace_min_mm, b = k * caps_.workspace_max_mm;
  caps_.workspace_min_mm = glm::min(a, b);
  caps_.workspace_max_mm = glm::max(a, b);
  if (c_.stable_stiffness_n_per_mm > 0.0)
    caps_.max_stiffness_n_per_mm = caps_.max_stiffness_n_per_mm > 0.0
                                       ? std::min(caps_.max_stiffness_n_per_mm, c_.stable_stiffness_n_per_mm)
                                       : c_.stable_stiffness_n_per_mm;
}

void CalibratedProbe::open() {
  inner_->open();
  mapCapabilities();  // a backend may learn its limits as it opens
}

IoStatus CalibratedProbe::read(ProbeState& out, int64_t now_ns) noexcept {
  const IoStatus s = inner_->read(out, now_ns);
  const glm::dvec3 k = c_.axis_sign * c_.axis_scale;
  out.position_mm *= k;
  out.velocity_mm_s *= k;
  return s;
}

IoStatus CalibratedProbe::write(const ProbeCommand& cmd) noexcept {
  // Clamped in the device frame first, so the limit holds whatever the scale.
  ProbeCommand c;
  c.force_n = clampForce(cmd.force_n, caps_.max_force_n) * c_.axis_sign * c_.force_sign * c_.force_scale;
  c.force_n = clampForce(c.force_n, inner_->capabilities().max_force_n);
  return inner_->write(c);
}

std::unique_ptr<Probe> withCalibration(std::unique_ptr<Probe> probe, const ProbeCalibration& c) {
  if (c.identity()) return probe;
  return std::make_unique<CalibratedProbe>(std::move(probe), c);
}

}  // namespace microsim
