#include "scene/fluid/field_grid.h"

#include <algorithm>

namespace microsim {

FieldGrid::FieldGrid(const Llo& start, const TissueTable& tissues) : dims_(start.meta().dims) {
  for (int l = 0; l < 256; ++l) target_[size_t(l)] = tissues[uint8_t(l)].target;
  const size_t n = size_t(dims_.x) * size_t(dims_.y) * size_t(dims_.z);
  cells_.assign(n, 0);
  start_labels_.assign(n, 0);
  // The starting labels, a slab at a time.
  const int slab = 8;
  std::vector<uint8_t> samples(size_t(dims_.x) * size_t(dims_.y) * slab);
  for (int z0 = 0; z0 < dims_.z; z0 += slab) {
    const int nz = std::min(slab, dims_.z - z0);
    start.copyBoxClamped({0, 0, z0}, {dims_.x, dims_.y, nz}, samples.data(), start_labels_.data() + index(0, 0, z0));
  }
  rebuild(start);
}

void FieldGrid::rebuild(const Llo& now) {
  rim_ = 0;
  std::fill(cells_.begin(), cells_.end(), uint8_t(0));
  refresh(now, {0, 0, 0}, dims_, nullptr);
}

void FieldGrid::refresh(const Llo& now, glm::ivec3 lo, glm::ivec3 hi, std::vector<uint32_t>* newly) {
  lo = glm::max(lo, glm::ivec3(0));
  hi = glm::min(hi, dims_);
  if (glm::any(glm::lessThanEqual(hi, lo))) return;
  const glm::ivec3 size = hi - lo;
  const size_t row = size_t(size.x), slice = row * size_t(size.y);
  // In slabs, so that a whole-scan rebuild needs no scan-sized scratch.
  const int slab = std::max(1, std::min(size.z, int((size_t(1) << 22) / std::max<size_t>(1, slice))));
  scratch_samples_.resize(slice * size_t(slab));
  scratch_labels_.resize(slice * size_t(slab));
  for (int z0 = lo.z; z0 < hi.z; z0 += slab) {
    const int nz = std::min(slab, hi.z - z0);
    now.copyBoxClamped({lo.x, lo.y, z0}, {size.x, size.y, nz}, scratch_samples_.data(), scratch_labels_.data());
    for (int z = 0; z < nz; ++z)
      for (int y = 0; y < size.y; ++y) {
        const uint8_t* lab = scratch_labels_.data() + size_t(z) * slice + size_t(y) * row;
        for (int x = 0; x < size.x; ++x) {
          const size_t i = index(lo.x + x, lo.y + y, z0 + z);
          const uint8_t was = start_labels_[i], is = lab[x];
          const uint8_t before = cells_[i];
          uint8_t c = uint8_t(before & (kRim | kQueued | kClaimed));
          if (is == 0) c |= was == 0 ? kOutside : kCavity;
          if (target_[is]) c |= kTumour;
          if (newly && (c & kCavity) && !(before & kCavity)) newly->push_back(uint32_t(i));
          cells_[i] = c;
        }
      }
  }
  rimBox(lo - 1, hi + 1);
}

void FieldGrid::rimBox(glm::ivec3 lo, glm::ivec3 hi) noexcept {
  lo = glm::max(lo, glm::ivec3(0));
  hi = glm::min(hi, dims_);
  const ptrdiff_t step[3] = {1, ptrdiff_t(dims_.x), ptrdiff_t(dims_.x) * dims_.y};
  for (int z = lo.z; z < hi.z; ++z)
    for (int y = lo.y; y < hi.y; ++y)
      for (int x = lo.x; x < hi.x; ++x) {
        const size_t i = index(x, y, z);
        bool rim = false;
        if (cells_[i] & kCavity) {
          const int v[3] = {x, y, z};
          for (int a = 0; a < 3 && !rim; ++a) {
            if (v[a] > 0 && (cells_[i - size_t(step[a])] & kTumour)) rim = true;
            if (v[a] + 1 < dims_[a] && (cells_[i + size_t(step[a])] & kTumour)) rim = true;
          }
        }
        const bool was = cells_[i] & kRim;
        if (rim == was) continue;
        if (rim) {
          cells_[i] |= kRim;
          ++rim_;
        } else {
          cells_[i] &= uint8_t(~kRim);
          --rim_;
        }
      }
}

}  // namespace microsim
