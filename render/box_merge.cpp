#include "render/box_merge.h"

#include <algorithm>

namespace microsim {

size_t VoxelBox::voxels() const noexcept {
  if (empty()) return 0;
  const glm::ivec3 s = hi - lo;
  return size_t(s.x) * size_t(s.y) * size_t(s.z);
}

void mergeBoxRuns(std::span<const VoxelBox> in, double slack, std::vector<VoxelBox>& out) {
  out.clear();
  VoxelBox run;
  double members = 0.0;  // the sum of the voxels of the boxes in the run
  bool open = false;
  for (const VoxelBox& b : in) {
    if (b.empty()) continue;
    if (open) {
      const VoxelBox u{glm::min(run.lo, b.lo), glm::max(run.hi, b.hi)};
      if (double(u.voxels()) <= slack * (members + double(b.voxels()))) {
        run = u;
        members += double(b.voxels());
        continue;
      }
      out.push_back(run);
    }
    run = b;
    members = double(b.voxels());
    open = true;
  }
  if (open) out.push_back(run);
}

}  // namespace microsim
