#pragma once
// Tool-tissue contact on the LLO: a god-object (proxy) that follows the device but
// stays outside solid tissue, sliding along surfaces; the force is a spring from the
// device to the proxy with the touched tissue's stiffness, plus damping, clamped to
// the device's limits. update() is noexcept, allocation-free and bounded (at most
// max_substeps point queries of O(1) each): safe on the 1 kHz haptic thread.
#include <glm/glm.hpp>

#include "scene/llo.h"
#include "scene/tissue.h"

namespace microsim {

// The contact model's force is the tissue's spring and damper, unclamped: the haptic
// loop alone clamps what it commands to the device's force limit, so that one place
// holds that rule.
struct ContactParams {
  double max_stiffness_n_per_mm = 3.0;    // device limit: tissue stiffness is capped to it (stability)
  int max_substeps = 48;                  // proxy moves of a quarter voxel per tick
};

struct ContactResult {
  glm::dvec3 proxy_mm{0.0};
  glm::dvec3 force_n{0.0};
  bool in_contact = false;
  uint8_t label = 0;  // tissue touched
};

class ProxyContact {
 public:
  ProxyContact(const Llo& llo, const TissueTable& tissues, ContactParams params) noexcept
      : llo_(llo), tissues_(tissues), p_(params) {}
  void reset(glm::dvec3 position_mm) noexcept { proxy_ = position_mm; }
  // device position and velocity in the scene frame [mm, mm/s].
  ContactResult update(glm::dvec3 device_mm, glm::dvec3 device_velocity_mm_s) noexcept;
  // True where tissue resists the tool: a label with stiffness and a sample above 0.
  bool solid(glm::dvec3 p_mm, uint8_t* label = nullptr) const noexcept;

 private:
  glm::dvec3 normalAt(glm::dvec3 p_mm, glm::dvec3 fallback) const noexcept;
  const Llo& llo_;
  const TissueTable& tissues_;
  ContactParams p_;
  glm::dvec3 proxy_{0.0};
};

}  // namespace microsim
