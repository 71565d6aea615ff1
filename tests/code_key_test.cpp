#include <gtest/gtest.h>

#include "scene/code_key.h"

namespace microsim {

TEST(CodeKey, PacksAndUnpacksEveryField) {
  const CodeKey k(7, 100, 5, 127);
  EXPECT_EQ(k.level(), 7);
  EXPECT_EQ(k.x(), 100u);
  EXPECT_EQ(k.y(), 5u);
  EXPECT_EQ(k.z(), 127u);
  EXPECT_TRUE(k.valid());
  EXPECT_EQ(CodeKey::fromBits(k.bits()), k);
}

TEST(CodeKey, ParentAndChildrenAreInverse) {
  const CodeKey k(3, 5, 2, 7);
  for (int c = 0; c < 8; ++c) {
    const CodeKey ch = k.child(c);
    EXPECT_EQ(ch.level(), 4);
    EXPECT_EQ(ch.parent(), k);
    EXPECT_EQ(ch.childIndex(), c);
  }
  EXPECT_EQ(k.child(5).x(), 11u);  // bit 0: high x
  EXPECT_EQ(k.child(5).y(), 4u);
  EXPECT_EQ(k.child(5).z(), 15u);  // bit 2: high z
}

TEST(CodeKey, EdgeAndOriginFollowTheLevel) {
  // A 256^3 tree (n = 8): level 5 nodes are 8 voxels wide.
  const CodeKey k(5, 3, 4, 31);
  EXPECT_EQ(k.edge(8), 8u);
  EXPECT_EQ(k.originX(8), 24u);
  EXPECT_EQ(k.originY(8), 32u);
  EXPECT_EQ(k.originZ(8), 248u);
  EXPECT_EQ(CodeKey::root().edge(8), 256u);
  EXPECT_EQ(CodeKey::containing(5, 8, 25, 39, 255), k);
}

TEST(CodeKey, NeighboursStopAtTheBoundary) {
  const CodeKey k(2, 0, 3, 1);
  CodeKey n;
  EXPECT_TRUE(k.neighbour(1, 0, 0, n));
  EXPECT_EQ(n, CodeKey(2, 1, 3, 1));
  EXPECT_FALSE(k.neighbour(-1, 0, 0, n));
  EXPECT_FALSE(k.neighbour(0, 1, 0, n));
  EXPECT_TRUE(k.neighbour(1, -1, 1, n));
  EXPECT_EQ(n, CodeKey(2, 1, 2, 2));
}

TEST(CodeKey, InvalidKeysAreDetected) {
  EXPECT_FALSE(CodeKey(2, 4, 0, 0).valid());  // x >= 2^level
  EXPECT_FALSE(CodeKey::fromBits(~uint64_t{0}).valid());
  EXPECT_TRUE(CodeKey(CodeKey::kMaxLevel, 0, 0, (1u << 19) - 1).valid());
}

static_assert(CodeKey(4, 1, 2, 3).child(7).parent() == CodeKey(4, 1, 2, 3), "constexpr key arithmetic");

}  // namespace microsim
