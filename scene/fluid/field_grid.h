#pragma once
// The operating field's view of the scan, one byte per voxel: where the cuts have left
// a cavity that blood can fill, where open air lies (outside the head: blood reaching it
// runs off), and the tumour's surface that blood can hide. Derived from the field's own
// LLO (what has been cut) and the session's starting LLO (what was there): a voxel is
// cavity where tissue was and is gone, outside where nothing ever was. refresh()
// re-derives a box after a cut. No threads; allocates only at construction (and in
// refresh's `newly` list).
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/llo.h"
#include "scene/tissue.h"

namespace microsim {

class FieldGrid {
 public:
  enum Bits : uint8_t {
    kCavity = 1u << 0,   // removed tissue: blood can stand here
    kOutside = 1u << 1,  // air that never held tissue (and the scan's border): blood runs off
    kTumour = 1u << 2,   // tumour (a target tissue) still there
    kRim = 1u << 3,      // cavity beside tumour: the tumour's exposed surface
    kQueued = 1u << 4,   // scratch for the flow (scene/fluid/pool_flow.h)
    kClaimed = 1u << 5,  // scratch for the flow
  };
  FieldGrid(const Llo& start, const TissueTable& tissues);

  glm::ivec3 dims() const noexcept { return dims_; }
  size_t index(int x, int y, int z) const noexcept {
    return (size_t(z) * size_t(dims_.y) + size_t(y)) * size_t(dims_.x) + size_t(x);
  }
  glm::ivec3 voxelOf(size_t i) const noexcept {
    return {int(i % size_t(dims_.x)), int(i / size_t(dims_.x) % size_t(dims_.y)), int(i / (size_t(dims_.x) * size_t(dims_.y)))};
  }
  bool inside(glm::ivec3 v) const noexcept {
    return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < dims_.x && v.y < dims_.y && v.z < dims_.z;
  }
  uint8_t& operator[](size_t i) noexcept { return cells_[i]; }
  uint8_t operator[](size_t i) const noexcept { return cells_[i]; }
  // The original label of voxel i (as the session began).
  uint8_t startLabel(size_t i) const noexcept { return start_labels_[i]; }
  // Cavity voxels beside tumour (kRim), the tumour's surface open to the field.
  size_t rimCount() const noexcept { return rim_; }

  // Re-derives the voxels in [lo, hi) (clipped to the scan) from `now`, and the rim one
  // voxel beyond. Appends to `newly` the voxels that became cavity.
  void refresh(const Llo& now, glm::ivec3 lo, glm::ivec3 hi, std::vector<uint32_t>* newly);
  // Everything again, from `now` (a reset: the starting LLO).
  void rebuild(const Llo& now);

 private:
  void rimBox(glm::ivec3 lo, glm::ivec3 hi) noexcept;
  glm::ivec3 dims_;
  std::vector<uint8_t> cells_, start_labels_;
  std::array<bool, 256> target_{};
  std::vector<uint8_t> scratch_samples_, scratch_labels_;
  size_t rim_ = 0;
};

}  // namespace microsim
