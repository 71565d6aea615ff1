#pragma once
// The forceps' grasp (the bipolar): with the pedal held on soft tissue the tines close
// on what the tip touches and hold it. Pulling away then stretches the tissue at its
// stiffness, a spring from where it was taken, up to the slip force; beyond that it
// slides between the tines (the anchor drags after the tool, so the pull stays at the
// slip force). Letting go of the pedal, or a reset, releases it. Bone is not grasped.
//
// Pure and deterministic: a few numbers of state; step() is noexcept, allocation-free
// and O(1). Haptic thread (or replay).
#include <glm/glm.hpp>

namespace microsim {

class Grasp {
 public:
  // closed: the pedal held; touching: the tip touches soft tissue of stiffness
  // k_n_per_mm at tool_mm (the contact's proxy, the tip's centre held outside tissue).
  // Returns the grasp's force on the tool [N].
  glm::dvec3 step(bool closed, bool touching, double k_n_per_mm, double slip_n, glm::dvec3 tool_mm) noexcept {
    if (!closed || slip_n <= 0.0) {
      held_ = false;
      return glm::dvec3(0.0);
    }
    if (!held_) {
      if (touching && k_n_per_mm > 0.0) {
        held_ = true;
        anchor_mm_ = tool_mm;
        k_ = k_n_per_mm;
      }
      return glm::dvec3(0.0);
    }
    const glm::dvec3 d = tool_mm - anchor_mm_;
    const double stretch = glm::length(d);
    if (k_ * stretch > slip_n) anchor_mm_ = tool_mm - d * (slip_n / (k_ * stretch));  // slides between the tines
    return -k_ * (tool_mm - anchor_mm_);
  }
  void release() noexcept { held_ = false; }
  bool held() const noexcept { return held_; }
  glm::dvec3 anchor_mm() const noexcept { return anchor_mm_; }

 private:
  bool held_ = false;
  glm::dvec3 anchor_mm_{0.0};
  double k_ = 0.0;
};

}  // namespace microsim
