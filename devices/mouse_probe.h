#pragma once
// The mouse and keyboard as a probe, for trainees without hardware. The window's
// input callbacks (render thread) store the pointer's scene position and buttons in a
// MouseInput; the haptic thread reads them through MouseProbe. Lock-free: plain
// atomics, each field read individually (a pose a millisecond stale is harmless).
// Its velocity is estimated from the pointer's moves and their times (mouse_probe.cpp).
#include <atomic>

#include "devices/probe.h"

namespace microsim {

struct MouseInput {
  std::atomic<double> x_mm{0.0}, y_mm{0.0}, z_mm{0.0};
  std::atomic<uint32_t> buttons{0};
  std::atomic<bool> connected{true};
};

class MouseProbe final : public Probe {
 public:
  MouseProbe(MouseInput& input, glm::dvec3 workspace_min_mm, glm::dvec3 workspace_max_mm);
  void open() override {}
  const ProbeCapabilities& capabilities() const noexcept override { return caps_; }
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override;
  IoStatus write(const ProbeCommand&) noexcept override { return IoStatus::kOk; }  // no force output
  void setSafe() noexcept override {}

 private:
  MouseInput& in_;
  ProbeCapabilities caps_;
  glm::dvec3 last_{0.0}, velocity_{0.0};  // haptic thread
  int64_t moved_ns_ = 0, interval_ns_ = 0;
  bool have_ = false;
  uint64_t seq_ = 0;
};

}  // namespace microsim
