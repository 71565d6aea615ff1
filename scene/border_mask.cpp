#include "scene/border_mask.h"

#include <cstddef>

namespace microsim {
namespace {
// Per axis, which of the three neighbour offsets (-1, 0, +1 as bits 0, 1, 2) mirror
// coordinate i: every voxel is seen by offset 0, the first layer also by -1, the
// last also by +1.
uint32_t sides(int i, int edge) noexcept { return 2u | (i == 0 ? 1u : 0u) | (i == edge - 1 ? 4u : 0u); }

constexpr uint32_t combine(uint32_t sx, uint32_t sy, uint32_t sz) noexcept {
  uint32_t m = 0;
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x)
        if ((sx >> x & 1u) && (sy >> y & 1u) && (sz >> z & 1u)) m |= 1u << (x + 3 * y + 9 * z);
  return m & kAllBorders;
}

// combine() for every (sx, sy, sz), 3 bits each.
struct CombineTable {
  uint32_t m[512];
  constexpr CombineTable() : m() {
    for (uint32_t i = 0; i < 512; ++i) m[i] = combine(i & 7u, (i >> 3) & 7u, i >> 6);
  }
};
constexpr CombineTable kCombine;
}  // namespace

BorderChange changedBorders(const uint8_t* a_samples, const uint8_t* a_labels, const uint8_t* b_samples,
                            const uint8_t* b_labels, int edge, bool* labels_differ) noexcept {
  BorderChange c{0, 0, false};
  bool any_label = false;
  size_t k = 0;
  for (int z = 0; z < edge; ++z)
    for (int y = 0; y < edge; ++y)
      for (int x = 0; x < edge; ++x, ++k) {
        const bool sample = a_samples[k] != b_samples[k];
        const bool label = (a_labels ? a_labels[k] : 0) != (b_labels ? b_labels[k] : 0);
        if (!sample && !label) continue;
        any_label |= label;
        // Interior voxels are mirrored by no neighbour; skip the combining work.
        const uint32_t sx = sides(x, edge), sy = sides(y, edge), sz = sides(z, edge);
        if (sx == 2u && sy == 2u && sz == 2u) continue;
        const uint32_t m = kCombine.m[sx | sy << 3 | sz << 6];
        if (sample) c.samples |= m;
        if (label) c.labels |= m;
      }
  if (labels_differ) *labels_differ = any_label;
  return c;
}

}  // namespace microsim
