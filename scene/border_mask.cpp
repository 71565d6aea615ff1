#include "scene/border_mask.h"

#include <bit>
#include <cstddef>
#include <cstring>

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

// The default 8^3 brick, a row at a time as one 64-bit word (byte x is bits 8x..8x+7
// on a little-endian machine): the same split into first, middle and last voxel.
void rows8(const uint8_t* as, const uint8_t* al, const uint8_t* bs, const uint8_t* bl, bool any_label,
           BorderChange& c) noexcept {
  constexpr uint64_t kFirst = 0xffu, kLast = uint64_t(0xff) << 56, kMiddle = ~(kFirst | kLast);
  const auto word = [](const uint8_t* p, size_t k) {
    uint64_t w = 0;
    if (p) std::memcpy(&w, p + k, 8);
    return w;
  };
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y) {
      const size_t k = size_t(z * 8 + y) * 8;
      const uint64_t ds = word(as, k) ^ word(bs, k);
      const uint64_t dl = any_label ? word(al, k) ^ word(bl, k) : 0;
      if ((ds | dl) == 0) continue;
      const uint32_t sy = sides(y, 8), sz = sides(z, 8);
      const auto add = [&](uint64_t part, uint32_t sx) {
        const uint32_t m = kCombine.m[sx | sy << 3 | sz << 6];
        if (ds & part) c.samples |= m;
        if (dl & part) c.labels |= m;
      };
      add(kFirst, sides(0, 8));
      add(kLast, sides(7, 8));
      if (sy != 2u || sz != 2u) add(kMiddle, 2u);
    }
}
}  // namespace

BorderChange changedBorders(const uint8_t* a_samples, const uint8_t* a_labels, const uint8_t* b_samples,
                            const uint8_t* b_labels, int edge, bool* labels_differ) noexcept {
  BorderChange c{0, 0, false};
  const size_t n = size_t(edge) * size_t(edge) * size_t(edge);
  // Null labels read as 0: compare against a zero row instead.
  static constexpr uint8_t kZeros[64] = {};
  const bool labels_null = !a_labels && !b_labels;
  bool any_label = false;
  if (!labels_null) {
    if (a_labels && b_labels) any_label = std::memcmp(a_labels, b_labels, n) != 0;
    else {
      const uint8_t* l = a_labels ? a_labels : b_labels;
      for (size_t i = 0; i < n && !any_label; ++i) any_label = l[i] != 0;
    }
  }
  if (labels_differ) *labels_differ = any_label;
  if (!any_label && std::memcmp(a_samples, b_samples, n) == 0) return c;
  if (edge == 8 && std::endian::native == std::endian::little) {
    rows8(a_samples, a_labels, b_samples, b_labels, any_label, c);
    return c;
  }
  // Other edges row by row: a row's voxels split into its first, its middle and its
  // last, which (with the row's y and z) name the neighbours that mirror them.
  // Interior rows matter only at their two ends.
  const auto differ = [](const uint8_t* a, const uint8_t* b, int x0, int x1) {
    for (int x = x0; x < x1; ++x)
      if (a[x] != b[x]) return true;
    return false;
  };
  // x ranges: [0, 1), [1, edge - 1), [edge - 1, edge); one voxel when edge is 1.
  const int ranges[3][2] = {{0, 1}, {1, edge - 1}, {edge - 1, edge}};
  for (int z = 0; z < edge; ++z)
    for (int y = 0; y < edge; ++y) {
      const size_t k = (size_t(z) * size_t(edge) + size_t(y)) * size_t(edge);
      const uint32_t sy = sides(y, edge), sz = sides(z, edge);
      const bool face = sy != 2u || sz != 2u;
      for (int r = 0; r < 3; ++r) {
        const int x0 = ranges[r][0], x1 = ranges[r][1];
        if ((r == 1 && !face) || x1 <= x0 || (r == 2 && edge == 1)) continue;
        const bool sample = differ(a_samples + k, b_samples + k, x0, x1);
        const bool label =
            any_label && differ(a_labels ? a_labels + k : kZeros, b_labels ? b_labels + k : kZeros, x0, x1);
        if (!sample && !label) continue;
        const uint32_t m = kCombine.m[(r == 1 ? 2u : sides(x0, edge)) | sy << 3 | sz << 6];
        if (sample) c.samples |= m;
        if (label) c.labels |= m;
      }
    }
  return c;
}

}  // namespace microsim
