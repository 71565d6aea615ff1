#include "devices/mouse_probe.h"

namespace microsim {

MouseProbe::MouseProbe(MouseInput& input, glm::dvec3 lo, glm::dvec3 hi) : in_(input) {
  caps_.name = "mouse";
  caps_.workspace_min_mm = lo;
  caps_.workspace_max_mm = hi;
  caps_.max_force_n = 0.0;
}

IoStatus MouseProbe::read(ProbeState& out, int64_t now_ns) noexcept {
  if (!in_.connected.load(std::memory_order_relaxed)) return IoStatus::kDisconnected;
  const glm::dvec3 p(in_.x_mm.load(std::memory_order_relaxed), in_.y_mm.load(std::memory_order_relaxed),
                     in_.z_mm.load(std::memory_order_relaxed));
  out.position_mm = glm::clamp(p, caps_.workspace_min_mm, caps_.workspace_max_mm);
  out.velocity_mm_s = last_ns_ ? (out.position_mm - last_) / (double(now_ns - last_ns_) * 1e-9) : glm::dvec3(0.0);
  out.buttons = in_.buttons.load(std::memory_order_relaxed);
  out.sequence = ++seq_;
  last_ = out.position_mm;
  last_ns_ = now_ns;
  return IoStatus::kOk;
}

}  // namespace microsim
