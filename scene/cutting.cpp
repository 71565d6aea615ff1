#include "scene/cutting.h"

#include <algorithm>
#include <cmath>

#include "scene/voxel_edit.h"

namespace microsim {

EditStatus carveSphere(Llo& llo, const TissueTable& tissues, const CutRecord& cut, RemovalCounts& counts,
                       CutChanges* changes) noexcept {
  (void)tissues;
  const glm::dvec3 sp = llo.meta().spacing_mm;
  const glm::dvec3 c(cut.centre_mm[0], cut.centre_mm[1], cut.centre_mm[2]);
  const double r = cut.radius_mm;
  if (!(r > 0.0) || !std::isfinite(r) || !std::isfinite(c.x + c.y + c.z)) return EditStatus::kOk;
  const glm::ivec3 lim(llo.treeEdge() - 1);
  const glm::ivec3 lo = glm::clamp(glm::ivec3(glm::floor((c - r) / sp)), glm::ivec3(0), lim);
  const glm::ivec3 hi = glm::clamp(glm::ivec3(glm::floor((c + r) / sp)), glm::ivec3(0), lim);
  VoxelEditor edit(llo, changes);
  const double r2 = r * r;
  const size_t tool = std::min<size_t>(cut.tool, kMaxTrayTools - 1);
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        const glm::dvec3 p = (glm::dvec3(x, y, z) + 0.5) * sp - c;
        if (glm::dot(p, p) > r2) continue;
        if (llo.sampleAt(x, y, z) == 0 && llo.labelAt(x, y, z) == 0) continue;  // nothing there
        VoxelEditor::Voxel v;
        const EditStatus st = edit.open(x, y, z, v);
        if (st == EditStatus::kWhite) continue;
        if (st != EditStatus::kOk) return st;
        *v.sample = 0;
        counts.removed[*v.label]++;
        counts.material[*v.label] += 1.0;
        counts.by_tool[tool] += 1.0;
        *v.label = 0;
        counts.voxels_touched++;
      }
  return EditStatus::kOk;
}

}  // namespace microsim
