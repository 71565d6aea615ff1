#include "scene/proximity.h"

#include <algorithm>
#include <cmath>

namespace microsim {

double distanceToLabels(const Llo& llo, const glm::dvec3& p_mm, uint32_t label_mask, double max_mm) noexcept {
  if (label_mask == 0 || !(max_mm > 0.0)) return -1.0;
  const glm::dvec3 sp = llo.meta().spacing_mm;
  const glm::ivec3 dims = llo.meta().dims;
  const glm::ivec3 lo = glm::max(glm::ivec3(glm::floor((p_mm - max_mm) / sp)), glm::ivec3(0));
  const glm::ivec3 hi = glm::min(glm::ivec3(glm::floor((p_mm + max_mm) / sp)), dims - 1);
  const double half_voxel = 0.5 * std::min({sp.x, sp.y, sp.z});
  double best2 = max_mm * max_mm;
  bool found = false;
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        if (!(labelBit(llo.labelAt(x, y, z)) & label_mask)) continue;
        const glm::dvec3 d = (glm::dvec3(x, y, z) + 0.5) * sp - p_mm;
        const double d2 = glm::dot(d, d);
        if (d2 <= best2) {
          best2 = d2;
          found = true;
        }
      }
  return found ? std::max(0.0, std::sqrt(best2) - half_voxel) : -1.0;
}

}  // namespace microsim
