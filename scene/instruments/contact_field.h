#pragma once
// The tissue's surface as an instrument feels it: a smoothed occupancy per voxel, built
// once from the labels at setup, so that a voxelised slope is felt as a slope.
//
// Why: the trilinear iso-surface of a binary voxelisation ripples about the true
// surface. Sampling a tilted plane's indicator aliases its edge into a low spatial
// frequency (0.34 cycles a voxel at 21 degrees: a period of 2.7 voxels) that the
// trilinear kernel passes almost whole, so a tip sliding 1 mm deep over bone felt a
// washboard of up to 0.36 mm (0.55 N). A discrete Gaussian of the indicator (sigma 1.1
// voxel) attenuates that component by exp(-2 pi^2 sigma^2 f^2), about 10x, and leaves the
// ½ level of a plane where it is (the kernel is symmetric): measured, 0.075 N on that
// slope (tests/instrument_test.cpp).
//
// Every solid voxel keeps an occupancy above ½ and every empty one below it (the clamps
// below), so a bone plate one voxel thick is still felt, and no air is felt as tissue:
// smoothing never adds nor removes a voxel, it only shapes the surface between them.
// Two fields: every solid tissue (what the tip touches) and rigid tissue alone (what the
// shaft touches).
//
// Built at setup (allocates: two bytes a voxel of the volume's extent); read on the
// haptic thread (noexcept, no allocation, O(1)). The field is of the scan as loaded:
// what instruments remove is counted by the sample (0: gone) and the worn material
// (scene/instruments/wear.h), which the contact multiplies in.
#include <cstdint>
#include <vector>

#include "scene/llo.h"
#include "scene/tissue.h"

namespace microsim {

class ContactField {
 public:
  static constexpr double kSigmaVoxels = 1.1;
  static constexpr int kRadius = 4;            // taps on each side (3.6 sigma)
  static constexpr double kSolidFloor = 0.52;  // a solid voxel's occupancy is at least this
  static constexpr double kEmptyCeiling = 0.48;

  ContactField() = default;
  // Setup: allocates 2 bytes per voxel of llo.meta().dims.
  ContactField(const Llo& llo, const TissueTable& tissues);

  // Occupancy in [0, 1] of the voxel at (x, y, z) [cube coordinates], as loaded; 0
  // outside the volume. Haptic thread: noexcept, O(1).
  double at(int x, int y, int z, bool rigid_only) const noexcept {
    if (unsigned(x) >= unsigned(dims_.x) || unsigned(y) >= unsigned(dims_.y) || unsigned(z) >= unsigned(dims_.z)) return 0.0;
    const size_t i = (size_t(z) * size_t(dims_.y) + size_t(y)) * size_t(dims_.x) + size_t(x);
    return (rigid_only ? rigid_[i] : solid_[i]) * (1.0 / 255.0);
  }
  bool empty() const noexcept { return solid_.empty(); }

 private:
  glm::ivec3 dims_{0};
  std::vector<uint8_t> solid_, rigid_;
};

}  // namespace microsim
