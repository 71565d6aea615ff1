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
  // The pointer moves once a frame (its events come with the window's), so the velocity
  // is the last move over the time since the move before, held between moves and zero
  // once the pointer has stayed still for two of those intervals: not a spike on the
  // tick it moved and nothing on the others.
  if (!have_ || out.position_mm != last_) {
    if (have_ && moved_ns_ > 0 && now_ns > moved_ns_) {
      interval_ns_ = now_ns - moved_ns_;
      velocity_ = (out.position_mm - last_) / (double(interval_ns_) * 1e-9);
    }
    last_ = out.position_mm;
    moved_ns_ = now_ns;
    have_ = true;
  } else if (now_ns - moved_ns_ > 2 * interval_ns_) {
    velocity_ = glm::dvec3(0.0);
  }
  out.velocity_mm_s = velocity_;
  out.buttons = in_.buttons.load(std::memory_order_relaxed);
  out.sequence = ++seq_;
  return IoStatus::kOk;
}

}  // namespace microsim
