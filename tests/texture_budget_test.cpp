// Scans larger than the texture budget: the paged brick atlas (render/brick_atlas.h)
// holds the bricks the views need, evicts by last use, shows a brick it has not sent as
// its mean, and never loses an edit to a brick that is not resident.
#include <gtest/gtest.h>

#include "render/gl_context.h"
#include "render/dense_volume.h"
#include "render/octant_renderer.h"
#include "render/reference_renderer.h"
#include "scene/cutting.h"
#include "scene/llo_encode.h"
#include "scene/nifti_io.h"
#include "scene/phantom.h"
#include "tests/fine_head.h"
#include "tests/gl_test_support.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

TransferFunction tfNamed(const char* name) {
  return TransferFunction::load(std::string(MICROSIM_SOURCE_DIR) + "/config/tf/" + name);
}

Camera closeUp(const Llo& llo, double az, double el, double dist, double fov, int size) {
  return test::orbitView(llo, "perspective", az, el, dist, size, fov);
}

// Draws frames of `cam` until no needed brick is missing (or `limit` frames); returns
// the frames drawn.
int settle(OctantRenderer& r, const Llo& llo, const Camera& cam, FrameTarget& target, int limit = 40) {
  for (int f = 1; f <= limit; ++f) {
    r.beginFrame();
    r.draw(llo, cam, {}, 1.0, target);
    if (r.bricksMissing() == 0) return f;
  }
  return limit;
}

Image unpaged(const Llo& llo, Proxies p, AtlasBorders b, const TransferFunction& tf, const Camera& cam) {
  OctantRenderer r(llo, p, 16, b);
  EXPECT_FALSE(r.paged());
  r.setTransferFunction(llo, tf);
  FrameTarget t(cam.width, cam.height);
  r.draw(llo, cam, {}, 1.0, t);
  return t.read();
}

// The atlas's least-recently-used order, slot by slot: a frame's needs take free
// slots first, then the slots used longest ago, never one used in the same frame.
TEST(PagedAtlas, EvictsTheLeastRecentlyUsedAndNothingUsedThisFrame) {
  test::glContext();
  const Llo llo = encodeLlo(makeCraniotomyPhantom(64), {8, 4.0, 0});
  std::vector<uint32_t> bricks;
  for (uint32_t i = 0; i < llo.nodeSlots() && bricks.size() < 16; ++i)
    if (llo.node(i).kind == NodeKind::kBrick) bricks.push_back(i);
  ASSERT_EQ(bricks.size(), 16u);
  BrickAtlas atlas(llo, AtlasBorders::kCopied, 8);  // 2 x 2 x 2 slots
  ASSERT_TRUE(atlas.paged());
  ASSERT_EQ(atlas.capacity(), 8u);
  EXPECT_EQ(atlas.textureBytes(), 8 * atlas.bytesPerSlot());
  auto resident = [&](uint32_t node) { return atlas.slotOf(llo.node(node).brick) != BrickAtlas::kNoSlot; };
  std::vector<uint32_t> changed;
  const std::span<const uint32_t> all(bricks);
  // Frame 1: the first eight take the eight free slots.
  BrickAtlas::Residency r = atlas.makeResident(llo, all.first(8), 1, 100, changed);
  EXPECT_EQ(r.uploaded, 8u);
  EXPECT_EQ(r.evicted, 0u);
  EXPECT_EQ(r.bytes, 8 * atlas.bytesPerSlot());
  EXPECT_EQ(changed.size(), 8u);
  // Frame 2 uses bricks 4..7 again; frame 3 needs 8..11: they take the slots of 0..3,
  // the least recently used.
  changed.clear();
  r = atlas.makeResident(llo, all.subspan(4, 4), 2, 100, changed);
  EXPECT_EQ(r.uploaded, 0u);
  EXPECT_TRUE(changed.empty());
  r = atlas.makeResident(llo, all.subspan(8, 4), 3, 100, changed);
  EXPECT_EQ(r.uploaded, 4u);
  EXPECT_EQ(r.evicted, 4u);
  EXPECT_EQ(changed.size(), 8u);  // four sent, four now shown as their mean
  for (int i = 0; i < 12; ++i) EXPECT_EQ(resident(bricks[i]), i >= 4) << i;
  // Frame 4 needs all twelve that frame 3 and 2 held plus four more: eight fit, the
  // rest are missing, since every slot is in use this frame.
  changed.clear();
  r = atlas.makeResident(llo, all.subspan(4, 12), 4, 100, changed);
  EXPECT_EQ(r.uploaded, 0u);
  EXPECT_EQ(r.missing, 4u);
  // The upload limit: frame 5 needs 0..3 back and may send two.
  r = atlas.makeResident(llo, all.first(4), 5, 2, changed);
  EXPECT_EQ(r.uploaded, 2u);
  EXPECT_EQ(r.missing, 2u);
  EXPECT_TRUE(resident(bricks[0]) && resident(bricks[1]) && !resident(bricks[2]));
  EXPECT_EQ(atlas.pagedIn(), 14u);
  EXPECT_EQ(atlas.evictions(), 6u);
  // A view that may evict only what has gone unused for three frames (a view drawn in
  // bands): at frame 6 the oldest slots were used at frame 4, so brick 12 stays out;
  // two frames are enough.
  changed.clear();
  r = atlas.makeResident(llo, all.subspan(12, 1), 6, 100, changed, 3);
  EXPECT_EQ(r.uploaded, 0u);
  EXPECT_EQ(r.missing, 1u);
  r = atlas.makeResident(llo, all.subspan(12, 1), 6, 100, changed, 2);
  EXPECT_EQ(r.uploaded, 1u);
  EXPECT_EQ(r.evicted, 1u);
}

// The phantom under a third of its bricks' texture: each view settles to the picture
// of an atlas that holds every brick, moving the view evicts what the old one used, and
// a cut made while its bricks were not resident shows when they come back.
TEST(PagedAtlas, ViewsSettleToTheWholeAtlasPictureAndCutsAreNeverLost) {
  test::glContext();
  const TransferFunction tf = tfNamed("default.json");
  struct Kind {
    Proxies proxies;
    AtlasBorders borders;
  };
  for (Kind k : {Kind{Proxies::kRegions, AtlasBorders::kCopied}, Kind{Proxies::kRegions, AtlasBorders::kNone},
                 Kind{Proxies::kLeaves, AtlasBorders::kCopied}}) {
    SCOPED_TRACE(std::string(proxiesName(k.proxies)) + (k.borders == AtlasBorders::kNone ? " borderless" : ""));
    Llo llo = encodeLlo(makeCraniotomyPhantom(128), {8, 4.0, 0}, nullptr, 4096, 1024);
    const size_t budget = OctantRenderer::atlasBudgetFor(llo, k.borders, llo.brickCount() / 3);
    OctantRenderer r(llo, k.proxies, 16, k.borders, budget);
    ASSERT_TRUE(r.paged());
    EXPECT_LE(r.textureBytes(), budget);
    r.setTransferFunction(llo, tf);
    const Camera left = closeUp(llo, 0, 20, 260, 20, 96), right = closeUp(llo, 180, 20, 260, 20, 96);
    FrameTarget t(96, 96);
    settle(r, llo, left, t);
    ASSERT_EQ(r.bricksMissing(), 0u);
    const Image paged_left = t.read();
    test::expectSimilar(paged_left, unpaged(llo, k.proxies, k.borders, tf, left), 50.0, "paged_left");
    settle(r, llo, right, t);
    ASSERT_EQ(r.bricksMissing(), 0u);
    EXPECT_GT(r.bricksEvicted(), 0u);
    test::expectSimilar(t.read(), unpaged(llo, k.proxies, k.borders, tf, right), 50.0, "paged_right");
    // A cut on the left side while the right is in view.
    const double mm = llo.meta().spacing_mm.x;
    CutRecord c;
    c.centre_mm[0] = float(108 * mm);
    c.centre_mm[1] = float(64 * mm);
    c.centre_mm[2] = float(70 * mm);
    c.radius_mm = float(12 * mm);
    c.dt_s = 0.0f;
    RemovalCounts removed;
    CutChanges changes;
    ASSERT_EQ(carveSphere(llo, TissueTable(), c, removed, &changes), EditStatus::kOk);
    ASSERT_GT(removed.voxels_touched, 0u);
    r.applyChanges(llo, changes.leaves, changes.split_roots);
    const size_t in_before = r.bricksPagedIn();
    settle(r, llo, left, t);
    ASSERT_EQ(r.bricksMissing(), 0u);
    EXPECT_GT(r.bricksPagedIn(), in_before);  // the left side's bricks came back
    const Image cut = t.read();
    test::expectSimilar(cut, unpaged(llo, k.proxies, k.borders, tf, left), 50.0, "paged_left_cut");
    EXPECT_LT(psnr(cut, paged_left), 40.0);  // and the cut shows
  }
}

// A budget that cannot hold the atlas's minimum, or the dense scan it was asked for,
// is refused with the figures.
TEST(PagedAtlas, ABudgetTooSmallIsRefusedWithItsFigures) {
  test::glContext();
  const Llo llo = encodeLlo(makeCraniotomyPhantom(64), {8, 4.0, 0});
  try {
    OctantRenderer r(llo, Proxies::kRegions, 0, AtlasBorders::kCopied, 100 << 10);
    FAIL() << "a 100 kB budget was taken";
  } catch (const GlError& e) {
    EXPECT_NE(std::string(e.what()).find("texture budget of 1 MB"), std::string::npos) << e.what();
  }
  try {
    OctantRenderer r(llo, Proxies::kDense, 0, AtlasBorders::kCopied, 100 << 10);
    FAIL() << "the dense renderer took a 100 kB budget";
  } catch (const GlError& e) {
    EXPECT_NE(std::string(e.what()).find("over the texture budget"), std::string::npos) << e.what();
  }
  // kAuto picks the atlas when the dense scan does not fit, and pages it if need be.
  const OctantRenderer fits(llo, Proxies::kAuto, 0, AtlasBorders::kCopied, 64 << 20);
  EXPECT_EQ(fits.proxies(), Proxies::kDense);
  const OctantRenderer atlas(llo, Proxies::kAuto, 0, AtlasBorders::kCopied, DenseVolume::bytesFor(llo));
  EXPECT_EQ(atlas.proxies(), Proxies::kRegions);
}

// Issue 17's test: a 512^3 scan made from ch2 (trilinear, with noise) under a budget of
// a quarter of its bytes. The microscope's close-up settles to the CPU reference; the
// whole head, which cannot fit, is drawn with the bricks missing as their means; back
// at the close-up, what the whole head took is evicted and the picture settles again.
TEST(PagedAtlas, AFineHeadUnderAQuarterOfItsBytesSettlesToTheReference) {
  MICROSIM_REQUIRE_FILE(MICROSIM_CH2);
  test::glContext();
  const Volume ch2 = readNifti(MICROSIM_CH2);
  const Volume fine = test::resampled(ch2, glm::ivec3(512), 217.0 / 512.0, 2);
  const Llo llo = encodeLlo(fine, {8, 0.0, 0});
  ASSERT_GT(llo.brickCount(), 200000u);  // the noise leaves almost no brick constant
  const size_t budget = fine.voxelCount() / 4;
  OctantRenderer r(llo, Proxies::kAuto, 0, AtlasBorders::kCopied, budget);
  ASSERT_EQ(r.proxies(), Proxies::kRegions);
  ASSERT_TRUE(r.paged());
  EXPECT_LE(r.textureBytes(), budget);
  const TransferFunction tf = tfNamed("opaque.json");
  r.setTransferFunction(llo, tf);
  const double step = llo.meta().spacing_mm.x;
  const Camera micro = closeUp(llo, 20, 70, 150, 15, 128);
  ReferenceRenderer ref(llo);
  const Image want = ref.render(micro, tf, {}, step);
  FrameTarget t(128, 128);
  auto settleAt = [&](const Camera& cam, FrameTarget& target) {
    for (int f = 0; f < 40; ++f) {
      r.beginFrame();
      r.draw(llo, cam, {}, step, target);
      if (r.bricksMissing() == 0) break;
    }
  };
  settleAt(micro, t);
  ASSERT_EQ(r.bricksMissing(), 0u);
  test::expectSimilar(t.read(), want, 35.0, "paged_fine_head_close_up");
  // The whole head, translucent: its rays reach more bricks than the budget holds.
  // The atlas fills, evicting the close-up's bricks that this view does not reach,
  // and then stays put: no brick the view reaches is evicted for another it reaches.
  const Camera whole = closeUp(llo, 200, 20, 0, 30, 128);
  r.setTransferFunction(llo, tfNamed("default.json"));
  FrameTarget other(128, 128);
  std::vector<size_t> paged_in;
  for (int f = 0; f < 12; ++f) {
    r.beginFrame();
    r.draw(llo, whole, {}, step, other);
    paged_in.push_back(r.bricksPagedIn());
  }
  EXPECT_GT(r.bricksMissing(), 0u);
  EXPECT_GT(r.bricksEvicted(), 0u);
  EXPECT_EQ(paged_in[11], paged_in[10]) << "the resident set churns over budget";
  EXPECT_LE(r.textureBytes(), budget);
  // Back to the close-up: it settles again, evicting what the whole head held.
  const size_t evicted = r.bricksEvicted();
  r.setTransferFunction(llo, tf);
  settleAt(micro, t);
  ASSERT_EQ(r.bricksMissing(), 0u);
  EXPECT_GT(r.bricksEvicted(), evicted);
  test::expectSimilar(t.read(), want, 35.0, "paged_fine_head_close_up_again");
  EXPECT_LE(r.textureBytes(), budget);
}

}  // namespace
}  // namespace microsim
