#pragma once
// Coalescing the boxes an edit re-sends: a frame's cut, or a 4D step, changes leaves
// that lie next to each other in the octree's order (Morton order: neighbours in space
// are mostly neighbours in the list). Sending each alone costs a call per texture and
// level, and re-sends what adjacent boxes share (the gradients' one-voxel margin, the
// coarser levels' blocks). A run of boxes becomes one while their bounding box holds at
// most `slack` times the voxels of the boxes in it, so a merged upload sends at most
// that much more than the boxes themselves, and usually less.
// Any thread; allocates only while `out` grows.
#include <cstddef>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace microsim {

struct VoxelBox {
  glm::ivec3 lo{0}, hi{0};  // [lo, hi) in voxels
  size_t voxels() const noexcept;
  bool empty() const noexcept { return glm::any(glm::lessThanEqual(hi, lo)); }
};

// The runs of `in` (in its order) merged into `out` (cleared first); empty boxes are
// dropped. slack >= 1.
void mergeBoxRuns(std::span<const VoxelBox> in, double slack, std::vector<VoxelBox>& out);

}  // namespace microsim
