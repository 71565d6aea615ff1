#pragma once
// What the position devices' read() share once a report is decoded: the velocity as the
// finite difference of successive positions over the haptic ticks that read them, the
// wire's two buttons (bit 0 the cut, bit 1 the clutch) and the reading's sequence.
// Haptic thread; noexcept, no allocation.
#include <cstdint>

#include <glm/glm.hpp>

#include "devices/probe.h"

namespace microsim {

class ReadingTrack {
 public:
  // Fills `out` with position p [mm] read at now_ns [ns]. continuous: the last position
  // belongs to the same track (false after the pose was lost: the velocity is 0).
  IoStatus fill(ProbeState& out, const glm::dvec3& p, uint32_t wire_buttons, int64_t now_ns,
                bool continuous = true) noexcept {
    const double dt = last_ns_ ? double(now_ns - last_ns_) * 1e-9 : 0.0;
    out.velocity_mm_s = dt > 0 && continuous ? (p - last_mm_) / dt : glm::dvec3(0.0);
    last_mm_ = p;
    last_ns_ = now_ns;
    out.position_mm = p;
    out.buttons = ((wire_buttons & 1u) ? kButtonCut : 0u) | ((wire_buttons & 2u) ? kButtonClutch : 0u);
    out.sequence = ++seq_;
    return IoStatus::kOk;
  }
  // The last position filled [mm] (`start` before the first).
  const glm::dvec3& lastMm() const noexcept { return last_mm_; }
  void start(const glm::dvec3& mm) noexcept { last_mm_ = mm; }

 private:
  glm::dvec3 last_mm_{0.0};
  int64_t last_ns_ = 0;
  uint64_t seq_ = 0;
};

}  // namespace microsim
