#pragma once
// Which neighbours of a brick see a change. A renderer that keeps a one-voxel border
// of copies around every brick (render/brick_atlas.h) must refresh a neighbour's
// border only where the voxels it mirrors changed. A border mask has one bit per
// direction (dx, dy, dz) in {-1, 0, 1}^3, bit (dx+1) + 3(dy+1) + 9(dz+1); bit 13, the
// brick itself, is never set. Plain functions: any thread, no allocation.
#include <cstdint>

namespace microsim {

inline constexpr uint32_t kAllBorders = ((1u << 27) - 1) & ~(1u << 13);

constexpr uint32_t borderBit(int dx, int dy, int dz) noexcept {
  return 1u << ((dx + 1) + 3 * (dy + 1) + 9 * (dz + 1));
}

// What one rewritten leaf asks of its neighbours' borders, and of its own labels.
struct BorderChange {
  uint32_t samples = kAllBorders;  // directions whose neighbour mirrors a changed sample
  uint32_t labels = kAllBorders;   // directions whose neighbour mirrors a changed label
  bool labels_in_place = false;    // the brick kept its pool slot and its labels
};

// The directions whose neighbour mirrors a voxel that differs between brick a and
// brick b (edge^3 samples and labels each, x fastest; null labels read as 0), and
// whether any label differs at all (labels_in_place is left false for the caller).
BorderChange changedBorders(const uint8_t* a_samples, const uint8_t* a_labels, const uint8_t* b_samples,
                            const uint8_t* b_labels, int edge, bool* labels_differ = nullptr) noexcept;

}  // namespace microsim
