#include <gtest/gtest.h>

#include <bit>
#include <fstream>

#include "scene/dllo_encode.h"
#include "scene/error.h"
#include "scene/phantom.h"
#include "scene/section_file.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

// 32^3 volumes with 8^3 bricks: the root's children are 16^3 octants, each white,
// a mean leaf (constant) or intermediate (noisy, split into 8 bricks).
enum class Fill { kWhite, kConst, kConst2, kConst3, kNoisy, kNoisy2 };

Volume volumeWith(Fill octant0) {
  Volume v;
  v.source = "table1";
  v.dims = glm::ivec3(32);
  v.samples.assign(v.voxelCount(), 0);
  for (int z = 0; z < 32; ++z)
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const bool in0 = x < 16 && y < 16 && z < 16;
        const Fill f = in0 ? octant0 : Fill::kConst;
        const uint32_t h = voxelHash(uint32_t(x), uint32_t(y), uint32_t(z), f == Fill::kNoisy2 ? 9 : 3);
        uint8_t s = 0;
        switch (f) {
          case Fill::kWhite: s = 0; break;
          case Fill::kConst: s = 50; break;
          case Fill::kConst2: s = 90; break;
          case Fill::kConst3: s = 130; break;
          case Fill::kNoisy: case Fill::kNoisy2: s = uint8_t(100 + (h & 15)); break;
        }
        v.samples[v.index(x, y, z)] = s;
      }
  return v;
}

Llo lloWith(Fill f) { return encodeLlo(volumeWith(f), {8, 0.0, 0}, nullptr, 256, 64); }

const DlloNode* nodeFor(const Dllo& d, CodeKey k) {
  for (const DlloNode& n : d.nodes)
    if (n.key == k) return &n;
  return nullptr;
}

// Checks one row of Table 1 at octant 0 of the root: the dLLO entry there, and that
// applying the dLLO to A gives B exactly.
void checkRow(Fill a, Fill b, bool expect_entry, DlloOp op, NodeKind kind, size_t changes = 1) {
  const Llo la = lloWith(a), lb = lloWith(b);
  const Dllo d = differenceLlo(la, lb);
  const CodeKey oct0 = CodeKey::root().child(0);
  const DlloNode* n = nodeFor(d, oct0);
  if (!expect_entry) {
    EXPECT_EQ(n, nullptr);
    EXPECT_TRUE(d.nodes.empty());  // nothing else changed: the root goes too
  } else {
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(n->op, op);
    EXPECT_EQ(n->kind, kind);
    ASSERT_FALSE(d.nodes.empty());
    EXPECT_EQ(d.nodes[0].op, DlloOp::kDescend);  // the root: I I with one changed child
    EXPECT_EQ(d.nodes[0].child_mask, 1);
    EXPECT_EQ(d.changed_octants, changes);
  }
  Llo work = la;
  ASSERT_EQ(applyDllo(work, d), ApplyStatus::kOk);
  EXPECT_EQ(work.decode().samples, lb.decode().samples);
  EXPECT_EQ(work.nodeCount(), lb.nodeCount());
}

TEST(Table1, EmptyEmptyIsRemoved) { checkRow(Fill::kWhite, Fill::kWhite, false, {}, {}); }
TEST(Table1, EmptyLeafIsKept) { checkRow(Fill::kWhite, Fill::kConst2, true, DlloOp::kReplace, NodeKind::kMean); }
TEST(Table1, EmptyIntermediateIsKept) { checkRow(Fill::kWhite, Fill::kNoisy, true, DlloOp::kReplace, NodeKind::kInterior); }
TEST(Table1, LeafEmptyLeavesAClearMarker) { checkRow(Fill::kConst2, Fill::kWhite, true, DlloOp::kClear, NodeKind::kEmpty); }
TEST(Table1, EqualLeavesAreRemoved) { checkRow(Fill::kConst2, Fill::kConst2, false, {}, {}); }
TEST(Table1, DifferentLeavesAreReplaced) { checkRow(Fill::kConst2, Fill::kConst3, true, DlloOp::kReplace, NodeKind::kMean); }
TEST(Table1, LeafIntermediateIsReplacedBySubtree) { checkRow(Fill::kConst2, Fill::kNoisy, true, DlloOp::kReplace, NodeKind::kInterior); }
TEST(Table1, IntermediateEmptyLeavesAClearMarker) { checkRow(Fill::kNoisy, Fill::kWhite, true, DlloOp::kClear, NodeKind::kEmpty); }
TEST(Table1, IntermediateLeafIsReplacedByTheLeaf) { checkRow(Fill::kNoisy, Fill::kConst2, true, DlloOp::kReplace, NodeKind::kMean); }
TEST(Table1, EqualIntermediatesAreRemovedWithTheirChildren) { checkRow(Fill::kNoisy, Fill::kNoisy, false, {}, {}); }
TEST(Table1, ChangedIntermediatesDescend) {
  // All eight bricks of the octant changed: eight replacements under one descend.
  checkRow(Fill::kNoisy, Fill::kNoisy2, true, DlloOp::kDescend, NodeKind::kInterior, 8);
}

TEST(Table1, LeavesWithinTheToleranceCountAsUnchanged) {
  Volume a = volumeWith(Fill::kNoisy), b = a;
  for (uint8_t& s : b.samples)
    if (s > 0) s = uint8_t(s + 2);
  const Llo la = encodeLlo(a, {8, 0.0, 0}), lb = encodeLlo(b, {8, 0.0, 0});
  EXPECT_FALSE(differenceLlo(la, lb, 1).nodes.empty());
  EXPECT_TRUE(differenceLlo(la, lb, 2).nodes.empty());
}

void expectChainExact(const Volume4D& v, const LloParams& p) {
  const DlloSeries s = encode4d(v, p, 0);
  ASSERT_EQ(s.frames(), v.count);
  Llo work = s.first;
  for (int k = 1; k <= v.count; ++k) {
    if (k > 1) { ASSERT_EQ(applyDllo(work, s.deltas[size_t(k - 2)]), ApplyStatus::kOk) << "frame " << k; }
    const Llo own = encodeLlo(v.frame(k - 1), p);
    const Volume a = work.decode(), b = own.decode();
    ASSERT_EQ(a.samples, b.samples) << "frame " << k;
    ASSERT_EQ(a.labels, b.labels) << "frame " << k;
    EXPECT_EQ(work.nodeCount(), own.nodeCount()) << "frame " << k;
    EXPECT_EQ(work.brickCount(), own.brickCount()) << "frame " << k;
  }
}

TEST(Dllo, ApplyingTheChainGivesEveryFramesOwnLlo) {
  expectChainExact(makeBolusPhantom(32, 12), {8, 0.0, 0});
  expectChainExact(makeBolusPhantom(64, 6), {4, 9.0, 0});
}

TEST(Dllo, RealFourDScansRoundTrip) {
  const std::string d = MICROSIM_NIBABEL_DATA;
  MICROSIM_REQUIRE_FILE(d + "/example4d.nii.gz");
  expectChainExact(loadVolume4D(d + "/example4d.nii.gz"), {8, 0.0, 0});
  expectChainExact(loadVolume4D(d + "/functional.nii"), {4, 0.0, 0});
}

// The reverse dLLO recorded while applying a step gives the tree it started from back,
// exactly (no difference left between them): for every pair of Table 1's octant
// fills, and along the bolus and a real 4D scan.
void expectUndoRestores(const Llo& before, const Dllo& d, const std::string& what) {
  Llo work = before;
  Dllo undo;
  ASSERT_EQ(applyDllo(work, d, nullptr, &undo), ApplyStatus::kOk) << what;
  EXPECT_EQ(undo.nodes.empty(), d.nodes.empty()) << what;
  EXPECT_EQ(undo.changed_octants, d.changed_octants) << what;
  ASSERT_EQ(applyDllo(work, undo), ApplyStatus::kOk) << what;
  EXPECT_TRUE(differenceLlo(work, before).nodes.empty()) << what;
  EXPECT_EQ(work.decode().samples, before.decode().samples) << what;
  EXPECT_EQ(work.nodeCount(), before.nodeCount()) << what;
  EXPECT_EQ(work.brickCount(), before.brickCount()) << what;
}

// Along a series: each step's undo gives the tree before it back.
void expectEachStepUndoes(const DlloSeries& s, const std::string& name) {
  Llo work = s.first;
  for (size_t k = 0; k < s.deltas.size(); ++k) {
    expectUndoRestores(work, s.deltas[k], name + " step " + std::to_string(k + 2));
    ASSERT_EQ(applyDllo(work, s.deltas[k]), ApplyStatus::kOk);
  }
}

TEST(Dllo, EachStepsUndoGivesThePreviousTreeBack) {
  const Fill fills[] = {Fill::kWhite, Fill::kConst, Fill::kConst2, Fill::kConst3, Fill::kNoisy, Fill::kNoisy2};
  for (Fill a : fills)
    for (Fill b : fills) {
      const Llo la = lloWith(a);
      expectUndoRestores(la, differenceLlo(la, lloWith(b)), "fills " + std::to_string(int(a)) + "," + std::to_string(int(b)));
    }
  // The whole tree appears and vanishes: a clear and a replace at the root.
  Volume empty = volumeWith(Fill::kWhite);
  std::fill(empty.samples.begin(), empty.samples.end(), uint8_t(0));
  const Llo none = encodeLlo(empty, {8, 0.0, 0}, nullptr, 256, 64), some = lloWith(Fill::kNoisy);
  expectUndoRestores(none, differenceLlo(none, some), "empty to full");
  expectUndoRestores(some, differenceLlo(some, none), "full to empty");
  expectEachStepUndoes(encode4d(makeBolusPhantom(32, 8), {8, 0.0, 0}, 0), "bolus");
}

TEST(Dllo, EachStepOfARealFourDScanUndoesToThePreviousTree) {
  const std::string d = MICROSIM_NIBABEL_DATA;
  MICROSIM_REQUIRE_FILE(d + "/example4d.nii.gz");
  expectEachStepUndoes(encode4d(loadVolume4D(d + "/example4d.nii.gz"), {8, 0.0, 0}, 0), "example4d");
}

TEST(Dllo, TheBolusChangesOnlyWhereTheContrastFlows) {
  Encode4dStats st;
  const DlloSeries s = encode4d(makeBolusPhantom(64, 16), {8, 0.0, 0}, 0, &st);
  EXPECT_LT(st.dllo_bytes * 4, st.llo_bytes_total);
  for (size_t c : st.changed_octants) EXPECT_GT(c, 0u);
}

// Border masks: which neighbours mirror a changed voxel.
TEST(BorderMask, OnlyTheNeighboursThatMirrorAChangeAreNamed) {
  constexpr int e = 8;
  std::vector<uint8_t> a(e * e * e, 10), b = a, la(e * e * e, 1), lb = la;
  auto at = [](int x, int y, int z) { return size_t((z * e + y) * e + x); };
  bool labels_differ = true;
  EXPECT_EQ(changedBorders(a.data(), la.data(), b.data(), lb.data(), e, &labels_differ).samples, 0u);
  EXPECT_FALSE(labels_differ);
  b[at(3, 4, 5)] = 11;  // inside: no neighbour sees it
  EXPECT_EQ(changedBorders(a.data(), la.data(), b.data(), lb.data(), e).samples, 0u);
  b[at(0, 4, 5)] = 11;  // on the -x face: the -x neighbour only
  EXPECT_EQ(changedBorders(a.data(), la.data(), b.data(), lb.data(), e).samples, borderBit(-1, 0, 0));
  b[at(7, 7, 3)] = 11;  // on the +x+y edge: +x, +y and the +x+y neighbour
  EXPECT_EQ(changedBorders(a.data(), la.data(), b.data(), lb.data(), e).samples,
            borderBit(-1, 0, 0) | borderBit(1, 0, 0) | borderBit(0, 1, 0) | borderBit(1, 1, 0));
  b = a;
  b[at(0, 0, 7)] = 11;  // a corner: the seven neighbours around it
  const uint32_t corner = changedBorders(a.data(), la.data(), b.data(), lb.data(), e).samples;
  EXPECT_EQ(std::popcount(corner), 7);
  EXPECT_TRUE(corner & borderBit(-1, -1, 1));
  EXPECT_FALSE(corner & borderBit(1, 0, 0));
  // Labels apart from samples.
  lb[at(4, 7, 2)] = 2;
  const BorderChange c = changedBorders(a.data(), la.data(), a.data(), lb.data(), e, &labels_differ);
  EXPECT_EQ(c.samples, 0u);
  EXPECT_EQ(c.labels, borderBit(0, 1, 0));
  EXPECT_TRUE(labels_differ);
  // Null labels read as 0.
  EXPECT_EQ(changedBorders(a.data(), nullptr, a.data(), la.data(), e).labels, kAllBorders);
}

// The row-wise, early-out mask against its definition, voxel by voxel: a voxel at
// (x, y, z) is mirrored by every neighbour (dx, dy, dz) whose face, edge or corner it
// lies on. Random sparse and dense changes, every brick edge the LLO allows, labels
// present or null on either side.
TEST(BorderMask, EqualsTheVoxelByVoxelDefinition) {
  auto reference = [](const std::vector<uint8_t>& a, const uint8_t* la, const std::vector<uint8_t>& b,
                      const uint8_t* lb, int e) {
    BorderChange c{0, 0, false};
    size_t k = 0;
    for (int z = 0; z < e; ++z)
      for (int y = 0; y < e; ++y)
        for (int x = 0; x < e; ++x, ++k) {
          const bool ds = a[k] != b[k], dl = (la ? la[k] : 0) != (lb ? lb[k] : 0);
          for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                if (dx == 0 && dy == 0 && dz == 0) continue;
                auto on = [e](int i, int d) { return d == 0 || (d < 0 ? i == 0 : i == e - 1); };
                if (!on(x, dx) || !on(y, dy) || !on(z, dz)) continue;
                if (ds) c.samples |= borderBit(dx, dy, dz);
                if (dl) c.labels |= borderBit(dx, dy, dz);
              }
        }
    return c;
  };
  uint32_t seed = 1;
  auto next = [&seed] { return seed = seed * 1664525u + 1013904223u; };
  for (int e : {1, 2, 4, 8, 16}) {
    const size_t n = size_t(e) * size_t(e) * size_t(e);
    for (int trial = 0; trial < 60; ++trial) {
      std::vector<uint8_t> a(n), b, la(n), lb;
      for (size_t i = 0; i < n; ++i) {
        a[i] = uint8_t(next() >> 24);
        la[i] = uint8_t(next() >> 30);
      }
      b = a;
      lb = la;
      const int changes = trial % 3 == 0 ? int(n) : 1 + int(next() % 4);  // dense or sparse
      for (int i = 0; i < changes; ++i) {
        const size_t at = next() % n;
        if (next() & 1) b[at] ^= 1;
        else lb[at] ^= 1;
      }
      const uint8_t* labels_a[] = {la.data(), nullptr, la.data()};
      const uint8_t* labels_b[] = {lb.data(), lb.data(), nullptr};
      for (int l = 0; l < 3; ++l) {
        bool differ = false;
        const BorderChange got = changedBorders(a.data(), labels_a[l], b.data(), labels_b[l], e, &differ);
        const BorderChange want = reference(a, labels_a[l], b, labels_b[l], e);
        ASSERT_EQ(got.samples, want.samples) << "edge " << e << " trial " << trial << " labels " << l;
        ASSERT_EQ(got.labels, want.labels) << "edge " << e << " trial " << trial << " labels " << l;
        bool any = false;
        for (size_t i = 0; i < n; ++i) any |= (labels_a[l] ? labels_a[l][i] : 0) != (labels_b[l] ? labels_b[l][i] : 0);
        EXPECT_EQ(differ, any);
      }
    }
  }
}

// Applying a dLLO says, per rewritten leaf, which borders changed: a brick for a
// brick is compared voxel by voxel; a new subtree or a cleared one asks for all.
TEST(BorderMask, ApplyingADlloNamesTheChangedBorders) {
  const Llo la = lloWith(Fill::kNoisy);
  // Brick (8..15, 0..7, 0..7) of octant 0 changes inside, and on its +y face.
  Volume vb = volumeWith(Fill::kNoisy);
  vb.samples[vb.index(11, 3, 4)] ^= 1;
  vb.samples[vb.index(12, 7, 2)] ^= 1;
  const Llo lb = encodeLlo(vb, {8, 0.0, 0}, nullptr, 256, 64);
  ApplyChanges ch;
  Llo work = la;
  ASSERT_EQ(applyDllo(work, differenceLlo(la, lb), &ch), ApplyStatus::kOk);
  ASSERT_EQ(ch.leaves.size(), 1u);
  ASSERT_EQ(ch.borders.size(), 1u);
  EXPECT_EQ(ch.borders[0].samples, borderBit(0, 1, 0));
  EXPECT_EQ(ch.borders[0].labels, 0u);
  EXPECT_TRUE(ch.borders[0].labels_in_place);  // same labels, and the pool gave the slot back
  EXPECT_TRUE(ch.border_roots.empty());        // leaf for leaf: the mask says it all
  EXPECT_EQ(ch.roots.size(), 1u);              // the display order still hears of it
  ApplyChanges cleared;
  Llo work2 = la;
  ASSERT_EQ(applyDllo(work2, differenceLlo(la, lloWith(Fill::kWhite)), &cleared), ApplyStatus::kOk);
  EXPECT_EQ(cleared.border_roots.size(), 1u);
  ApplyChanges split;
  Llo work3 = lloWith(Fill::kConst2);
  ASSERT_EQ(applyDllo(work3, differenceLlo(work3, la), &split), ApplyStatus::kOk);
  EXPECT_EQ(split.border_roots.size(), 1u);  // a mean leaf became a subtree
  for (const BorderChange& b : split.borders) EXPECT_EQ(b.samples, kAllBorders);
}

TEST(DlloFile, RoundTripAndDecodeOfAnyFrame) {
  test::TempDir dir;
  const Volume4D v = makeBolusPhantom(32, 10);
  const DlloSeries s = encode4d(v, {8, 0.0, 0}, 0);
  writeDllo(dir.file("b.dllo"), s);
  const DlloSeries back = loadDllo(dir.file("b.dllo"));
  ASSERT_EQ(back.frames(), 10);
  for (int k : {1, 5, 10}) EXPECT_EQ(frameLlo(back, k).decode().samples, encodeLlo(v.frame(k - 1), {8, 0.0, 0}).decode().samples);
  EXPECT_THROW(frameLlo(back, 11), InputError);
}

// A header that claims larger pools than its own sections could ever fill is refused
// before anything is allocated: the capacities are checked against the node records and
// bricks the file holds, not only against the cube's geometry (which let a 10 kB file
// re-headed as a 2048^3 cube ask for about 256 GiB).
TEST(DlloFile, CapacitiesBeyondWhatTheFileHoldsAreRefused) {
  test::TempDir dir;
  DlloSeries s = encode4d(makeBolusPhantom(32, 6), {8, 0.0, 0}, 0);
  size_t records = 0, bricks = 0;
  for (const Dllo& d : s.deltas) {
    records += d.nodes.size();
    bricks += d.brick_count;
  }
  const uint64_t n1 = s.first.nodeCount(), b1 = s.first.brickCount();
  ASSERT_LE(s.node_capacity, n1 + records);  // what the encoder writes fits
  ASSERT_LE(s.brick_capacity, b1 + bricks);
  writeDllo(dir.file("fits.dllo"), s);
  EXPECT_NO_THROW(loadDllo(dir.file("fits.dllo")));
  // What loading a re-headed copy says.
  const auto refusal = [&](const std::string& name, uint64_t nodes, uint64_t bricks_cap) -> std::string {
    DlloSeries big = s;
    big.node_capacity = nodes;
    big.brick_capacity = bricks_cap;
    writeDllo(dir.file(name), big);
    try {
      loadDllo(dir.file(name));
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  const std::string b = refusal("bricks.dllo", s.node_capacity, b1 + bricks + 1);
  EXPECT_NE(b.find("bricks.dllo"), std::string::npos) << b;
  EXPECT_NE(b.find("field 'brick capacity' is " + std::to_string(b1 + bricks + 1)), std::string::npos) << b;
  const std::string n = refusal("nodes.dllo", n1 + records + 1, s.brick_capacity);
  EXPECT_NE(n.find("field 'node capacity'"), std::string::npos) << n;
}

TEST(DlloFile, CorruptFilesAreRefusedWithTheirName) {
  test::TempDir dir;
  writeDllo(dir.file("b.dllo"), encode4d(makeBolusPhantom(32, 6), {8, 0.0, 0}, 0));
  std::ifstream in(dir.file("b.dllo"), std::ios::binary);
  const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
  for (size_t at : {size_t(3), size_t(40), bytes.size() / 2, bytes.size() - 3}) {
    std::vector<uint8_t> b = bytes;
    b[at] ^= 0x40;
    try {
      loadDlloFromBytes(b, "bad.dllo");
      ADD_FAILURE() << "flip at " << at << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.dllo"), std::string::npos);
    }
  }
  EXPECT_THROW(loadDlloFromBytes(std::span(bytes).first(bytes.size() / 3), "cut.dllo"), InputError);
  // Structural damage behind the checksums (in the dLLO node records) is caught by
  // the node checks and by replaying the chain.
  const SectionedFile sf = parseSectionedFile(bytes, "b.dllo", {'M', 'S', 'I', 'M', 'D', 'L', 'L', 'O'}, 1);
  const std::span<const uint8_t> dnod = sf.section(fourCc("DNOD"), "b.dllo");
  const size_t start = size_t(dnod.data() - bytes.data());
  ASSERT_GT(dnod.size(), 200u);
  size_t refused = 0;
  for (size_t at = start; at < start + 200; at += 3) {
    std::vector<uint8_t> b = bytes;
    b[at] ^= 0xff;
    try {
      loadDlloFromBytes(b, "flip.dllo", false);
    } catch (const InputError&) {
      ++refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "unexpected exception type: " << e.what();
    }
  }
  EXPECT_GT(refused, 0u);
}

}  // namespace
}  // namespace microsim
