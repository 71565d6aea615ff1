#pragma once
// A device config's "calibration" block: what `microsim probe-test` measured on the
// device, applied to it in every session. Any config (hid, usb, falcon) may hold it:
//
//   "calibration": {"axis_sign": [1, -1, 1], "axis_scale": [1, 1, 1],
//                   "force_sign": [1, 1, 1], "force_scale": 1.0,
//                   "stable_stiffness_n_per_mm": 1.2}
//
// axis_sign and axis_scale map the positions the backend reports into the device
// frame the simulator uses (position = sign * scale * reported); a flipped axis flips
// its force with it, so the two stay one frame. force_sign flips a force component
// alone (an output wired or scaled backwards) and force_scale multiplies every force
// sent (the device renders too little or too much). stable_stiffness_n_per_mm, when
// above 0, bounds the stiffness a session may render (the bench's stability step).
//
// Parsing: setup time (allocates, throws InputError naming the file and field).
// CalibratedProbe: the Probe contract of the probe it wraps (read/write on the haptic
// thread: noexcept, no allocation, bounded).
#include <memory>

#include "devices/probe.h"
#include "scene/config_reader.h"

namespace microsim {

struct ProbeCalibration {
  glm::dvec3 axis_sign{1.0}, axis_scale{1.0}, force_sign{1.0};
  double force_scale = 1.0;
  double stable_stiffness_n_per_mm = 0.0;  // 0: not measured
  bool identity() const noexcept {
    return axis_sign == glm::dvec3(1.0) && axis_scale == glm::dvec3(1.0) && force_sign == glm::dvec3(1.0) &&
           force_scale == 1.0 && stable_stiffness_n_per_mm <= 0.0;
  }
};

// The keys a calibration block may hold (the schemas list the same).
inline constexpr std::string_view kCalibrationKeys[]{"axis_sign", "axis_scale", "force_sign", "force_scale",
                                                     "stable_stiffness_n_per_mm"};
// Reads top's "calibration" block; the identity when absent.
ProbeCalibration parseCalibration(const cfg::Object& top);

// The probe with its calibration applied: positions and velocities into the device
// frame, forces back out of it, the workspace and stiffness limit as calibrated.
class CalibratedProbe final : public Probe {
 public:
  CalibratedProbe(std::unique_ptr<Probe> inner, const ProbeCalibration& c);
  void open() override;
  const ProbeCapabilities& capabilities() const noexcept override { return caps_; }
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override;
  IoStatus write(const ProbeCommand& cmd) noexcept override;
  void setSafe() noexcept override { inner_->setSafe(); }
  void setDeviceThreadPriority(int p) noexcept override { inner_->setDeviceThreadPriority(p); }
  bool deviceThreadRealtime() const noexcept override { return inner_->deviceThreadRealtime(); }
  Probe& inner() noexcept { return *inner_; }

 private:
  void mapCapabilities();
  std::unique_ptr<Probe> inner_;
  ProbeCalibration c_;
  ProbeCapabilities caps_;
};

// `probe` wrapped in its calibration, or itself where the calibration is the identity.
std::unique_ptr<Probe> withCalibration(std::unique_ptr<Probe> probe, const ProbeCalibration& c);

}  // namespace microsim
