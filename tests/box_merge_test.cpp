#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "render/box_merge.h"

// Coalescing an edit's boxes (render/box_merge.h), against unions worked by hand and a
// brute-force cover check.
namespace microsim {
namespace {

VoxelBox cube(glm::ivec3 lo, int edge) { return {lo, lo + edge}; }

TEST(BoxMerge, NeighboursBecomeTheirUnionAndDistantBoxesStayApart) {
  std::vector<VoxelBox> out;
  // Two 8^3 leaves face to face: one 16x8x8 box, no voxel more than the two.
  const std::vector<VoxelBox> pair{cube({0, 0, 0}, 8), cube({8, 0, 0}, 8)};
  mergeBoxRuns(pair, 1.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].lo, glm::ivec3(0));
  EXPECT_EQ(out[0].hi, glm::ivec3(16, 8, 8));
  // Far apart: a box over both would hold 64^2 x 8 / 1024 = 32 times their voxels.
  const std::vector<VoxelBox> apart{cube({0, 0, 0}, 8), cube({56, 56, 0}, 8)};
  mergeBoxRuns(apart, 1.5, out);
  EXPECT_EQ(out.size(), 2u);
  // Three of the four cubes of a 16x16x8 square: 2048 voxels for 1536, 4/3 of them.
  const std::vector<VoxelBox> ell{cube({0, 0, 0}, 8), cube({8, 0, 0}, 8), cube({0, 8, 0}, 8)};
  mergeBoxRuns(ell, 1.5, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].voxels(), 2048u);
  mergeBoxRuns(ell, 1.25, out);
  EXPECT_EQ(out.size(), 2u) << "the third cube would make the run 4/3 of its voxels";
  // Empty boxes are dropped; nothing in, nothing out.
  const std::vector<VoxelBox> empty{VoxelBox{{4, 4, 4}, {4, 9, 9}}};
  mergeBoxRuns(empty, 2.0, out);
  EXPECT_TRUE(out.empty());
}

// Random leaves of a 64^3 scan in Morton order (as the octree lists them): every voxel of
// every leaf lies in a merged box, the merged boxes hold at most `slack` times the
// leaves' voxels, and far fewer boxes go than leaves came.
TEST(BoxMerge, EveryLeafVoxelIsCoveredAndTheBoxesHoldAtMostTheSlack) {
  std::mt19937 rng(7);
  std::vector<VoxelBox> leaves;
  auto morton = [](uint32_t i) {  // the cell of Morton index i in an 8^3 grid of 8^3 leaves
    glm::ivec3 c(0);
    for (int b = 0; b < 3; ++b)
      for (int a = 0; a < 3; ++a) c[a] |= int((i >> (3 * b + a)) & 1u) << b;
    return c;
  };
  // A cut's worth: the cells within a ball, in Morton order.
  for (uint32_t i = 0; i < 512; ++i) {
    const glm::ivec3 c = morton(i);
    const glm::dvec3 d = glm::dvec3(c) - glm::dvec3(3.5, 4.0, 2.5);
    if (glm::dot(d, d) <= 4.0 || std::uniform_int_distribution<int>(0, 40)(rng) == 0) leaves.push_back(cube(c * 8, 8));
  }
  ASSERT_GT(leaves.size(), 20u);
  for (double slack : {1.0, 1.25, 1.5, 2.0}) {
    std::vector<VoxelBox> out;
    mergeBoxRuns(leaves, slack, out);
    size_t in_voxels = 0, out_voxels = 0;
    for (const VoxelBox& b : leaves) in_voxels += b.voxels();
    for (const VoxelBox& b : out) out_voxels += b.voxels();
    EXPECT_LE(double(out_voxels), slack * double(in_voxels)) << slack;
    EXPECT_LT(out.size(), leaves.size()) << slack;
    for (const VoxelBox& l : leaves) {
      bool covered = false;
      for (const VoxelBox& b : out) covered = covered || (glm::all(glm::greaterThanEqual(l.lo, b.lo)) && glm::all(glm::lessThanEqual(l.hi, b.hi)));
      EXPECT_TRUE(covered) << "a leaf at " << l.lo.x << "," << l.lo.y << "," << l.lo.z << " with slack " << slack;
    }
    std::printf("slack %.2f: %zu leaves -> %zu boxes, %.2fx their voxels\n", slack, leaves.size(), out.size(),
                double(out_voxels) / double(in_voxels));
  }
}

}  // namespace
}  // namespace microsim
