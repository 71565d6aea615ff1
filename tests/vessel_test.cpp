// The vessel: a tube around a smooth curve, labelled where it crosses brain.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scene/error.h"
#include "scene/vessel.h"

namespace microsim {
namespace {

// 64^3 at 0.5 mm: brain everywhere except a skull slab (z < 4 mm) and a tumour label
// in one corner.
Volume brainBlock() {
  Volume v;
  v.source = "block";
  v.dims = glm::ivec3(64);
  v.spacing_mm = glm::dvec3(0.5);
  v.samples.assign(v.voxelCount(), 100);
  v.labels.assign(v.voxelCount(), kLabelBrain);
  for (int z = 0; z < 64; ++z)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        if (z < 8) v.labels[v.index(x, y, z)] = kLabelSkull;
        else if (x >= 56 && y >= 56) v.labels[v.index(x, y, z)] = kLabelTumour;
      }
  return v;
}

TEST(Vessel, AStraightVesselHasTheVolumeOfItsCapsule) {
  Volume v = brainBlock();
  VesselSpec s;
  s.path_mm = {{4, 16, 16}, {28, 16, 16}};  // 24 mm along x, through brain only
  s.radius_mm = 2.0;
  const size_t n = insertVessel(v, s);
  const double mm3 = double(n) * 0.125;
  // A cylinder with a round cap at each end (the tube ends at its end points).
  const double capsule = std::numbers::pi * 4.0 * 24.0 + 4.0 / 3.0 * std::numbers::pi * 8.0;
  EXPECT_NEAR(mm3, capsule, 0.06 * capsule);  // voxelised rim
  size_t labelled = 0;
  for (size_t i = 0; i < v.voxelCount(); ++i)
    if (v.labels[i] == kLabelVessel) {
      ++labelled;
      EXPECT_EQ(v.samples[i], s.intensity);
    }
  EXPECT_EQ(labelled, n);
  // The voxel on the axis is in; one 2.5 mm off it is not.
  EXPECT_EQ(v.labels[v.index(32, 32, 32)], kLabelVessel);
  EXPECT_EQ(v.labels[v.index(32, 37, 32)], kLabelBrain);
}

TEST(Vessel, ACurvedVesselPassesThroughItsPointsAndSparesBoneAndTumour) {
  Volume v = brainBlock();
  VesselSpec s;
  s.path_mm = {{2, 2, 2}, {16, 20, 12}, {31, 31, 20}};  // starts in the skull, ends in the tumour
  s.radius_mm = 1.0;
  const std::vector<glm::dvec3> line = vesselCentreline(s, 0.25);
  ASSERT_GT(line.size(), 100u);
  for (size_t i = 1; i < line.size(); ++i) EXPECT_LE(glm::length(line[i] - line[i - 1]), 0.25 + 1e-9);
  auto nearest = [&](glm::dvec3 p) {
    double d = 1e9;
    for (const glm::dvec3& q : line) d = std::min(d, glm::length(q - p));
    return d;
  };
  for (const glm::dvec3& p : s.path_mm) EXPECT_LT(nearest(p), 1e-9) << "the curve passes through each point";
  ASSERT_GT(insertVessel(v, s), 0u);
  for (int z = 0; z < 64; ++z)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const uint8_t l = v.labels[v.index(x, y, z)];
        if (z < 8) {
          EXPECT_EQ(l, kLabelSkull);
        } else if (x >= 56 && y >= 56) {
          EXPECT_EQ(l, kLabelTumour);
        }
      }
}

TEST(Vessel, BadSpecsAreRefused) {
  Volume v = brainBlock();
  VesselSpec one;
  one.path_mm = {{1, 1, 1}};
  EXPECT_THROW(insertVessel(v, one), InputError);
  VesselSpec thin;
  thin.path_mm = {{1, 1, 1}, {5, 5, 5}};
  thin.radius_mm = 0.05;
  EXPECT_THROW(insertVessel(v, thin), InputError);
  Volume unlabelled = brainBlock();
  unlabelled.labels.clear();
  EXPECT_THROW(insertVessel(unlabelled, thin), InputError);
}

}  // namespace
}  // namespace microsim
