// Cleaning a segmentation's islands (scene/label_islands.h), on volumes made by hand:
// every figure is counted from the construction.
#include <gtest/gtest.h>

#include <algorithm>

#include "scene/label_islands.h"

namespace microsim {
namespace {

const glm::ivec3 kDims(16, 16, 16);
size_t at(int x, int y, int z) { return (size_t(z) * 16 + size_t(y)) * 16 + size_t(x); }

// Bone (2) below z = 8, skin (1) above. In the bone: a lone skin voxel, a skin island of
// three in a row and a diagonal pair of skin voxels (two islands: they share an edge, not
// a face). In the skin: a 27-voxel cube of bone (kept: not under 27) and a lone voxel of
// brain (4) at the bone's surface, with 4 skin and 1 bone face neighbours.
std::vector<uint8_t> head() {
  std::vector<uint8_t> l(16 * 16 * 16);
  for (int z = 0; z < 16; ++z)
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) l[at(x, y, z)] = z < 8 ? 2 : 1;
  l[at(3, 3, 3)] = 1;
  for (int x = 6; x < 9; ++x) l[at(x, 10, 2)] = 1;
  l[at(12, 4, 4)] = 1;
  l[at(13, 5, 4)] = 1;
  for (int z = 10; z < 13; ++z)
    for (int y = 10; y < 13; ++y)
      for (int x = 10; x < 13; ++x) l[at(x, y, z)] = 2;
  l[at(4, 12, 8)] = 4;
  return l;
}

TEST(LabelIslands, SmallIslandsMergeIntoTheTissueAroundThemAndNothingElseChanges) {
  std::vector<uint8_t> l = head();
  const std::vector<uint8_t> before = l;
  const std::vector<size_t> counted = countLabelIslands(l, kDims, 27);
  EXPECT_EQ(counted[1], 4u);  // the lone voxel, the row of three, the diagonal pair
  EXPECT_EQ(counted[2], 0u);  // the 27-voxel cube is not under 27
  EXPECT_EQ(counted[4], 1u);
  const IslandStats st = mergeLabelIslands(l, kDims, 27);
  EXPECT_EQ(st.components, 5u);
  EXPECT_EQ(st.voxels, 1u + 3u + 2u + 1u);
  EXPECT_EQ(l[at(3, 3, 3)], 2);
  for (int x = 6; x < 9; ++x) EXPECT_EQ(l[at(x, 10, 2)], 2);
  EXPECT_EQ(l[at(12, 4, 4)], 2);
  EXPECT_EQ(l[at(13, 5, 4)], 2);
  EXPECT_EQ(l[at(4, 12, 8)], 1);  // brain: most of its face neighbours are skin
  EXPECT_EQ(l[at(11, 11, 11)], 2);  // the cube stays
  size_t changed = 0;
  for (size_t i = 0; i < l.size(); ++i) changed += l[i] != before[i];
  EXPECT_EQ(changed, st.voxels);  // nothing else moved
  const std::vector<size_t> after = countLabelIslands(l, kDims, 27);
  EXPECT_TRUE(std::all_of(after.begin(), after.end(), [](size_t c) { return c == 0; }));
  // A size of 0 or 1 keeps the labels as read.
  std::vector<uint8_t> kept = before;
  EXPECT_EQ(mergeLabelIslands(kept, kDims, 1).components, 0u);
  EXPECT_EQ(kept, before);
}

// A label alone in the volume has no tissue around it to merge into: it stays.
TEST(LabelIslands, ALabelAloneInTheVolumeStays) {
  std::vector<uint8_t> l(8, 3);
  EXPECT_EQ(mergeLabelIslands(l, glm::ivec3(2, 2, 2), 27).components, 0u);
  EXPECT_EQ(l, std::vector<uint8_t>(8, 3));
}

}  // namespace
}  // namespace microsim
