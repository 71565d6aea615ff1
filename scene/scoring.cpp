#include "scene/scoring.h"


namespace microsim {

LabelCounts countLabels(const Llo& llo) {
  LabelCounts c{};
  const glm::ivec3 d = llo.meta().dims;
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) c[llo.labelAt(x, y, z)]++;
  return c;
}

Score computeScore(const RemovalCounts& removed, const LabelCounts& initial, const TissueTable& tissues,
                   double voxel_mm3) noexcept {
  Score s;
  uint64_t target = 0, target_removed = 0, healthy = 0, approach = 0;
  for (int l = 1; l < 256; ++l) {
    if (tissues[uint8_t(l)].target) {
      target += initial[size_t(l)];
      target_removed += removed.removed[l];
    } else if (tissues[uint8_t(l)].approach) {
      approach += removed.removed[l];
    } else {
      healthy += removed.removed[l];
    }
  }
  s.tumour_removed_mm3 = double(target_removed) * voxel_mm3;
  s.healthy_removed_mm3 = double(healthy) * voxel_mm3;
  s.approach_removed_mm3 = double(approach) * voxel_mm3;
  if (target > 0) s.tumour_removed_fraction = double(target_removed) / double(target);
  return s;
}

}  // namespace microsim
