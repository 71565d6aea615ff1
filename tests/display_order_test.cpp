#include <gtest/gtest.h>

#include <random>

#include "render/display_order.h"
#include "scene/cutting.h"
#include "scene/llo_encode.h"
#include "scene/phantom.h"

namespace microsim {
namespace {

struct Box {
  glm::dvec3 lo, hi;
};
Box boxOf(const Llo& llo, uint32_t i) {
  const LloNode& n = llo.node(i);
  const glm::dvec3 o(llo.nodeOrigin(n));
  return {o, o + double(llo.nodeEdge(n))};
}

// In a correct back-to-front order no leaf is drawn before a leaf that lies behind
// it. For two disjoint boxes of a grid there is an axis that separates them; along
// it, with the eye at e (or view direction d), we know which one is nearer.
void expectBackToFront(const Llo& llo, const std::vector<uint32_t>& order, glm::dvec3 eye, bool parallel,
                       glm::dvec3 dir) {
  std::vector<Box> boxes;
  for (uint32_t i : order) boxes.push_back(boxOf(llo, i));
  size_t violations = 0;
  for (size_t a = 0; a < boxes.size(); ++a)
    for (size_t b = a + 1; b < boxes.size(); ++b) {
      // b is drawn after a: b must not be farther than a along any separating axis
      // where the eye is outside the gap.
      for (int ax = 0; ax < 3; ++ax) {
        const bool b_high = boxes[b].lo[ax] >= boxes[a].hi[ax];
        const bool b_low = boxes[b].hi[ax] <= boxes[a].lo[ax];
        if (!b_high && !b_low) continue;
        bool b_farther;
        if (parallel) b_farther = b_high ? dir[ax] > 0 : dir[ax] < 0;
        else {
          const double plane = b_high ? boxes[a].hi[ax] : boxes[a].lo[ax];
          b_farther = b_high ? eye[ax] < plane : eye[ax] > plane;
        }
        // Separated on this axis with b beyond a: a may occlude b, so b must come first.
        if (b_farther) {
          // Only a violation if no other axis separates them the other way round.
          bool excused = false;
          for (int o = 0; o < 3; ++o) {
            if (o == ax) continue;
            const bool bh = boxes[b].lo[o] >= boxes[a].hi[o], bl = boxes[b].hi[o] <= boxes[a].lo[o];
            if (!bh && !bl) continue;
            const bool bf = parallel ? (bh ? dir[o] > 0 : dir[o] < 0)
                                     : (bh ? eye[o] < boxes[a].hi[o] : eye[o] > boxes[a].lo[o]);
            excused |= !bf;
          }
          violations += !excused;
        }
      }
    }
  EXPECT_EQ(violations, 0u);
}

Llo smallTree() { return encodeLlo(makeCraniotomyPhantom(32), {4, 9.0, 0}, nullptr, 2048, 512); }

TEST(DisplayOrder, EveryParallelClassIsBackToFront) {
  const Llo llo = smallTree();
  const DisplayOrder order(llo);
  ASSERT_GT(order.leafCount(), 50u);
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 d((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
    ASSERT_EQ(DisplayOrder::viewClass(d), c);
    std::vector<uint32_t> nodes;
    for (const auto& e : order.parallel(c)) nodes.push_back(e.node);
    expectBackToFront(llo, nodes, {}, true, d);
  }
}

TEST(DisplayOrder, PerspectiveIsBackToFrontWithTheEyeOutsideOrInside) {
  const Llo llo = smallTree();
  for (glm::dvec3 eye : {glm::dvec3(-20, 50, 16), glm::dvec3(16.2, 15.1, 17.3), glm::dvec3(3, 30, 9)}) {
    std::vector<uint32_t> nodes;
    DisplayOrder::perspective(llo, eye, nodes);
    EXPECT_EQ(nodes.size(), DisplayOrder(llo).leafCount());
    expectBackToFront(llo, nodes, eye, false, {});
  }
}

TEST(DisplayOrder, SplicingSplitLeavesEqualsARebuild) {
  Llo llo = encodeLlo(makeCraniotomyPhantom(64), {8, 16.0, 0}, nullptr, 4096, 1024);
  DisplayOrder spliced(llo);
  std::mt19937 rng(5);
  const TissueTable tissues;
  for (int k = 0; k < 20; ++k) {
    CutRecord r;
    for (float& c : r.centre_mm) c = float(std::uniform_real_distribution<>(40, 160)(rng));
    r.radius_mm = 6.0f;
    RemovalCounts counts;
    CutChanges ch;
    ASSERT_EQ(carveSphere(llo, tissues, r, counts, &ch), EditStatus::kOk);
    spliced.replaceSubtrees(llo, ch.split_roots);
  }
  const DisplayOrder rebuilt(llo);
  for (int c = 0; c < 8; ++c) {
    ASSERT_EQ(spliced.parallel(c).size(), rebuilt.parallel(c).size());
    for (size_t i = 0; i < rebuilt.parallel(c).size(); ++i) ASSERT_EQ(spliced.parallel(c)[i].node, rebuilt.parallel(c)[i].node);
  }
}

TEST(DisplayOrder, SplicingASubtreeThatWasWhiteFindsItsPlace) {
  Volume v;
  v.source = "t";
  v.dims = glm::ivec3(32);
  v.samples.assign(v.voxelCount(), 0);
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) v.samples[v.index(x, y, z)] = uint8_t(50 + x);
  Llo llo = encodeLlo(v, {8, 0.0, 0}, nullptr, 64, 8);
  DisplayOrder order(llo);
  ASSERT_EQ(order.leafCount(), 1u);
  // Add a brick where everything was white (as applying a dLLO does).
  const uint32_t parent = llo.find(CodeKey(1, 1, 1, 1).parent());
  ASSERT_NE(parent, kNoNode);
  const uint32_t n1 = llo.allocNode();
  llo.node(n1).key = CodeKey(1, 1, 1, 1);
  llo.node(n1).kind = NodeKind::kMean;
  llo.node(n1).mean = 9;
  llo.node(parent).children[7] = n1;
  llo.mapCells(n1);
  order.replaceSubtrees(llo, std::vector<CodeKey>{CodeKey(1, 1, 1, 1)});
  const DisplayOrder rebuilt(llo);
  for (int c = 0; c < 8; ++c) {
    ASSERT_EQ(order.parallel(c).size(), 2u);
    EXPECT_EQ(order.parallel(c)[0].node, rebuilt.parallel(c)[0].node);
    EXPECT_EQ(order.parallel(c)[1].node, rebuilt.parallel(c)[1].node);
  }
}

// A one-cell leaf that comes back in its own node slot changes no entry; one that
// comes back in another slot (as a dLLO step can leave it) must be spliced in.
TEST(DisplayOrder, AOneCellLeafInANewNodeSlotIsSplicedIn) {
  const Volume v = makeCraniotomyPhantom(32);
  Llo llo = encodeLlo(v, {8, 0.0, 0}, nullptr, 4096, 512);
  DisplayOrder order(llo);
  // The first brick leaf, one cell.
  uint32_t old = kNoNode;
  for (uint32_t i = 0; i < llo.nodeSlots() && old == kNoNode; ++i)
    if (llo.node(i).kind == NodeKind::kBrick) old = i;
  ASSERT_NE(old, kNoNode);
  const CodeKey key = llo.node(old).key;
  ASSERT_EQ(key.level(), llo.meta().tree_log2 - llo.meta().brick_log2);
  // Same slot: nothing to do.
  order.replaceSubtrees(llo, std::vector<CodeKey>{key});
  auto expectRebuilt = [&] {
    const DisplayOrder rebuilt(llo);
    for (int c = 0; c < 8; ++c) {
      ASSERT_EQ(order.parallel(c).size(), rebuilt.parallel(c).size());
      for (size_t i = 0; i < rebuilt.parallel(c).size(); ++i) ASSERT_EQ(order.parallel(c)[i].node, rebuilt.parallel(c)[i].node);
    }
  };
  expectRebuilt();
  // Another slot: allocate before freeing, so the index differs.
  const uint32_t parent = llo.find(key.parent());
  ASSERT_NE(parent, kNoNode);
  const uint32_t fresh = llo.allocNode();
  ASSERT_NE(fresh, old);
  llo.node(fresh) = llo.node(old);
  for (uint32_t& c : llo.node(parent).children)
    if (c == old) c = fresh;
  llo.freeNode(old);
  llo.mapCells(fresh);
  order.replaceSubtrees(llo, std::vector<CodeKey>{key});
  expectRebuilt();
}

}  // namespace
}  // namespace microsim
