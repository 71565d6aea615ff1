#pragma once
// The view's frustum, or one per damage rectangle of an incremental frame, as planes in
// the scene's mm: the octants, blocks and faces that meet none are not drawn (the
// microscope's close-up culls most of the head). Render thread; no GL, no allocation.
#include <cstddef>

#include <glm/glm.hpp>

#include "render/camera.h"
#include "render/frame.h"

namespace microsim {

struct ViewFrusta {
  ViewFrusta(const Camera& cam, const FrameTarget& target);
  // Whether the box [lo_mm, hi_mm] meets any of them.
  bool meets(const glm::dvec3& lo_mm, const glm::dvec3& hi_mm) const noexcept;
  glm::dvec4 planes[Damage::kMax][6];
  size_t count = 0;
};

}  // namespace microsim
