#include <gtest/gtest.h>

#include <cmath>

#include "scene/error.h"
#include "scene/llo_encode.h"
#include "scene/nifti_io.h"
#include "scene/phantom.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

// Visits every reachable node.
template <typename F>
void forEachNode(const Llo& llo, uint32_t i, F&& f) {
  const LloNode& n = llo.node(i);
  f(i, n);
  if (n.kind == NodeKind::kInterior)
    for (uint32_t c : n.children)
      if (c != kNoNode) forEachNode(llo, c, f);
}

TEST(LloEncode, PhantomRoundTripIsBitExactWhenLossless) {
  const Volume v = makeCraniotomyPhantom(64);
  EncodeCounts c;
  const Llo llo = encodeLlo(v, {8, 0.0, -1}, &c);
  const Volume d = llo.decode();
  EXPECT_EQ(d.samples, v.samples);
  EXPECT_EQ(d.labels, v.labels);
  EXPECT_EQ(c.nodes, llo.nodeCount());
  EXPECT_EQ(c.voxel_leaves, llo.brickCount());
}

TEST(LloEncode, RealHeadRoundTripIsBitExactWhenLossless) {
  MICROSIM_REQUIRE_FILE(MICROSIM_CH2);
  const Volume v = readNifti(MICROSIM_CH2);
  for (int threshold : {-1, 0}) {  // 0 drops only zero voxels, which decode as zero
    EncodeCounts c;
    const Llo llo = encodeLlo(v, {8, 0.0, threshold}, &c);
    EXPECT_EQ(llo.treeEdge(), 256);
    EXPECT_EQ(llo.decode().samples, v.samples) << "threshold " << threshold;
    if (threshold == 0) { EXPECT_GT(c.white_dropped, 0u); }
  }
}

TEST(LloEncode, MeanLeavesStayWithinTheVarianceBound) {
  const Volume v = makeCraniotomyPhantom(64);
  for (double nu : {4.0, 9.0, 25.0}) {
    const Llo llo = encodeLlo(v, {4, nu, 0});
    size_t mean_leaves = 0;
    forEachNode(llo, 0, [&](uint32_t, const LloNode& n) {
      if (n.kind != NodeKind::kMean) return;
      ++mean_leaves;
      const glm::ivec3 o = llo.nodeOrigin(n);
      const int e = llo.nodeEdge(n);
      double se = 0.0, count = 0.0;
      for (int z = o.z; z < o.z + e; ++z)
        for (int y = o.y; y < o.y + e; ++y)
          for (int x = o.x; x < o.x + e; ++x) {
            const double orig = (x < v.dims.x && y < v.dims.y && z < v.dims.z) ? v.samples[v.index(x, y, z)] : 0.0;
            se += (orig - n.mean) * (orig - n.mean);
            count += 1;
            if (x < v.dims.x && y < v.dims.y && z < v.dims.z) { ASSERT_EQ(v.labels[v.index(x, y, z)], n.label); }
          }
      EXPECT_LT(std::sqrt(se / count), std::sqrt(nu));
    });
    EXPECT_GT(mean_leaves, 0u) << "nu " << nu;
  }
}

TEST(LloEncode, LeavesRespectTheMinimumEdge) {
  const Volume v = makeCraniotomyPhantom(64);
  const Llo llo = encodeLlo(v, {8, 9.0, 0});
  forEachNode(llo, 0, [&](uint32_t, const LloNode& n) {
    if (n.kind == NodeKind::kBrick) { EXPECT_EQ(llo.nodeEdge(n), 8); }
    if (n.kind == NodeKind::kMean) { EXPECT_GE(llo.nodeEdge(n), 8); }
    if (n.kind == NodeKind::kInterior) { EXPECT_GT(llo.nodeEdge(n), 8); }
  });
}

TEST(LloEncode, WhiteOctantsAreNotStored) {
  Volume v;
  v.source = "test";
  v.dims = glm::ivec3(32);
  v.samples.assign(v.voxelCount(), 0);
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) v.samples[v.index(x, y, z)] = uint8_t(10 + x);
  EncodeCounts c;
  const Llo llo = encodeLlo(v, {8, 0.0, 0}, &c);
  EXPECT_EQ(c.voxel_leaves, 1u);
  EXPECT_EQ(c.nodes, 3u);  // root, one level-1 child, one brick
  EXPECT_EQ(c.white_dropped, 7u + 7u);
  EXPECT_EQ(llo.leafAtCell(3, 3, 3), kNoNode);
  EXPECT_EQ(llo.sampleAt(5, 0, 0), 15);
}

TEST(LloEncode, PadsNonPowerOfTwoVolumesWithoutResampling) {
  Volume v;
  v.source = "test";
  v.dims = glm::ivec3(20, 9, 5);
  v.spacing_mm = glm::dvec3(0.5, 1.0, 3.0);
  for (int i = 0; i < 20 * 9 * 5; ++i) v.samples.push_back(uint8_t(i % 251));
  const Llo llo = encodeLlo(v, {4, 0.0, -1});
  EXPECT_EQ(llo.treeEdge(), 32);
  EXPECT_EQ(llo.meta().dims, v.dims);
  EXPECT_EQ(llo.meta().spacing_mm, v.spacing_mm);
  const Volume d = llo.decode();
  EXPECT_EQ(d.dims, v.dims);
  EXPECT_EQ(d.samples, v.samples);
  EXPECT_EQ(llo.sampleAt(25, 0, 0), 0);  // padding
}

TEST(LloEncode, TrilinearSamplingMatchesTheDenseVolume) {
  const Volume v = makeCraniotomyPhantom(32);
  const Llo llo = encodeLlo(v, {8, 0.0, -1});
  // At voxel centres trilinear equals the voxel; halfway it is the average.
  EXPECT_FLOAT_EQ(llo.sampleTrilinear({10.5f, 12.5f, 14.5f}), float(v.samples[v.index(10, 12, 14)]));
  const float expect = 0.5f * (float(v.samples[v.index(10, 12, 14)]) + float(v.samples[v.index(11, 12, 14)]));
  EXPECT_FLOAT_EQ(llo.sampleTrilinear({11.0f, 12.5f, 14.5f}), expect);
  EXPECT_EQ(llo.labelAt(16, 16, 16), v.labels[v.index(16, 16, 16)]);
}

// Box copies (the brick atlas packs slots with them) read exactly what row copies
// read, clamped at the cube's faces, across mean, brick and white cells.
TEST(LloEncode, BoxCopiesEqualRowCopiesEverywhere) {
  const Llo llo = encodeLlo(makeCraniotomyPhantom(64), {8, 4.0, 0});
  const glm::ivec3 boxes[][2] = {{{-1, -1, -1}, {10, 10, 10}}, {{55, 7, 30}, {10, 10, 10}}, {{60, 60, 60}, {6, 5, 7}},
                                 {{3, -2, 17}, {1, 9, 8}},     {{20, 30, 40}, {33, 1, 2}},  {{-3, 62, 5}, {70, 4, 3}}};
  for (const auto& b : boxes) {
    const glm::ivec3 lo = b[0], size = b[1];
    const size_t n = size_t(size.x) * size_t(size.y) * size_t(size.z);
    std::vector<uint8_t> bs(n), bl(n), rs(n), rl(n);
    llo.copyBoxClamped(lo, size, bs.data(), bl.data());
    size_t k = 0;
    for (int z = 0; z < size.z; ++z)
      for (int y = 0; y < size.y; ++y, k += size_t(size.x))
        llo.copyRowClamped(lo.x, lo.y + y, lo.z + z, size.x, rs.data() + k, rl.data() + k);
    EXPECT_EQ(bs, rs) << lo.x << "," << lo.y << "," << lo.z;
    EXPECT_EQ(bl, rl) << lo.x << "," << lo.y << "," << lo.z;
  }
  // Every brick cell with its border (the atlas's slot, a path of its own), samples
  // alone or with labels, clamped where it meets a face of the cube, and laid in a
  // wider box as the atlas lays runs of slots.
  const int b = llo.brickEdge(), se = b + 2, cells = llo.cellsPerAxis();
  const size_t n = size_t(se) * size_t(se) * size_t(se);
  std::vector<uint8_t> bs(n), bl(n), only(n), rs(n), rl(n), wide(3 * n);
  for (int cz = 0; cz < cells; ++cz)
    for (int cy = 0; cy < cells; ++cy)
      for (int cx = 0; cx < cells; ++cx) {
        const glm::ivec3 lo = glm::ivec3(cx, cy, cz) * b - 1;
        llo.copyBoxClamped(lo, glm::ivec3(se), bs.data(), bl.data());
        llo.copyBoxClamped(lo, glm::ivec3(se), only.data(), nullptr);
        llo.copyPaddedCell({cx, cy, cz}, wide.data() + se, nullptr, 3 * size_t(se), 3 * size_t(se) * size_t(se));
        for (size_t row = 0; row < size_t(se) * size_t(se); ++row)
          ASSERT_TRUE(std::equal(only.begin() + std::ptrdiff_t(row * size_t(se)), only.begin() + std::ptrdiff_t((row + 1) * size_t(se)),
                                 wide.begin() + std::ptrdiff_t(row * 3 * size_t(se) + size_t(se))))
              << "row " << row << " of cell " << cx << "," << cy << "," << cz;
        size_t k = 0;
        for (int z = 0; z < se; ++z)
          for (int y = 0; y < se; ++y, k += size_t(se))
            llo.copyRowClamped(lo.x, lo.y + y, lo.z + z, se, rs.data() + k, rl.data() + k);
        ASSERT_EQ(bs, rs) << "cell " << cx << "," << cy << "," << cz;
        ASSERT_EQ(bl, rl) << "cell " << cx << "," << cy << "," << cz;
        ASSERT_EQ(only, rs) << "cell " << cx << "," << cy << "," << cz;
      }
}

TEST(LloEncode, EnsureBrickSplitsAMeanLeafFromThePool) {
  Volume v;
  v.source = "test";
  v.dims = glm::ivec3(32);
  v.samples.assign(v.voxelCount(), 77);
  v.labels.assign(v.voxelCount(), kLabelBrain);
  Llo llo = encodeLlo(v, {8, 0.0, 0}, nullptr, 24, 2);
  ASSERT_EQ(llo.nodeCount(), 1u);  // one mean leaf: the root
  int splits = 0;
  uint32_t leaf = kNoNode;
  ASSERT_EQ(llo.ensureBrickAt(20, 3, 30, &leaf, [](void* c, uint32_t) { ++*static_cast<int*>(c); }, &splits),
            EditStatus::kOk);
  EXPECT_EQ(splits, 2);  // 32 -> 16 -> 8
  EXPECT_EQ(llo.node(leaf).kind, NodeKind::kBrick);
  EXPECT_EQ(llo.nodeCount(), 17u);
  EXPECT_EQ(llo.decode().samples, v.samples);  // splitting changes no voxel
  EXPECT_EQ(llo.brickSamples(llo.node(leaf).brick)[0], 77);
  EXPECT_EQ(llo.brickLabels(llo.node(leaf).brick)[0], kLabelBrain);
  // Pools are bounded: a third brick does not fit.
  ASSERT_EQ(llo.ensureBrickAt(0, 0, 0, &leaf), EditStatus::kOk);
  EXPECT_EQ(llo.ensureBrickAt(0, 0, 8, &leaf), EditStatus::kBrickPoolFull);
  EXPECT_EQ(llo.ensureBrickAt(31, 31, 31, &leaf), EditStatus::kNodePoolFull);
}

TEST(LloEncode, RefusesBadParameters) {
  const Volume v = makeCraniotomyPhantom(16);
  EXPECT_THROW(encodeLlo(v, {6, 0.0, 0}), InputError);
  EXPECT_THROW(encodeLlo(v, {8, -1.0, 0}), InputError);
  EXPECT_THROW(encodeLlo(v, {8, 0.0, 300}), InputError);
}

}  // namespace
}  // namespace microsim
