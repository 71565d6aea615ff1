#include <gtest/gtest.h>

#include "render/brick_atlas.h"
#include "render/display_order.h"
#include "render/dllo_player.h"
#include "rt/render_setup.h"
#include "scene/dllo_encode.h"
#include "tests/gl_test_support.h"

namespace microsim {
namespace {

TEST(DlloPlayback, EveryFrameLooksLikeItsOwnLlo) {
  test::glContext();
  const Volume4D v = makeBolusPhantom(64, 8);
  const LloParams p{8, 0.0, 0};
  const DlloSeries s = encode4d(v, p, 0);
  TransferFunction tf = TransferFunction::parse(
      R"({"intensity": [[0,0,0,0,0],[60,0.6,0.5,0.5,0.02],[120,0.9,0.8,0.8,0.1],[255,1,0.3,0.2,0.9]]})", "tf");
  ViewArgs a;
  a.size = "128x128";
  const Camera cam = makeCamera(a, s.first.meta());
  const double step = stepMm(a, s.first.meta());
  DlloPlayer player(s, tf);
  FrameTarget target(cam.width, cam.height);
  // The player's picture against that of frame k's own LLO, drawn fresh.
  auto expectPlayerShows = [&](int k, const std::string& what) {
    player.draw(cam, step, target);
    const Image played = target.read();
    const Llo own = encodeLlo(v.frame(k - 1), p);
    OctantRenderer fresh(own);
    fresh.setTransferFunction(own, tf);
    fresh.draw(own, cam, {}, step, target);
    test::expectSimilar(played, target.read(), 35.0, what);
  };
  size_t full = 0;
  for (int k = 1; k <= s.frames(); ++k) {
    if (k > 1) {
      const StepStats st = player.step(false);
      EXPECT_GT(st.bytes_uploaded, 0u);
      full = std::max(full, st.bytes_uploaded);
    }
    ASSERT_EQ(player.frame(), k);
    expectPlayerShows(k, "dllo_frame" + std::to_string(k));
  }
  // Each step uploaded far less than the whole volume.
  EXPECT_LT(full * 4, size_t(64 * 64 * 64 * 2));
  // Seeking back rebuilds from LLO1 and shows that frame again.
  player.seek(3);
  expectPlayerShows(3, "dllo_seek3");
  // Looping wraps to the first frame with one dLLO step (LLO_N against LLO1), not a
  // rebuild: less than a whole upload, and the first frame's picture.
  player.seek(s.frames());
  const StepStats wrap = player.step(true);
  EXPECT_EQ(player.frame(), 1);
  EXPECT_FALSE(player.wrap().nodes.empty());
  EXPECT_GT(wrap.bytes_uploaded, 0u);
  EXPECT_LT(wrap.bytes_uploaded, player.renderer().bytesPerBrick() * player.working().brickCount());
  expectPlayerShows(1, "dllo_wrap");
  EXPECT_EQ(player.working().decode().samples, encodeLlo(v.frame(0), p).decode().samples);
}

// The exact check under the pictures: after every step (the loop's wrap included),
// with the border hints the dLLO gives, each brick's atlas slot holds its leaf and a
// border equal to its neighbours' voxels (samples and labels), and the display-order
// arrays equal a fresh pre-traversal; all while sending less than without the hints.
TEST(DlloPlayback, AfterEveryStepEachSlotHoldsItsBrickAndItsNeighboursBorder) {
  test::glContext();
  const DlloSeries s = encode4d(makeBolusPhantom(64, 8), {8, 0.0, 0}, 0);
  ASSERT_TRUE(s.first.meta().has_labels);
  Llo working = s.first, unhinted = s.first;
  BrickAtlas atlas(working), plain(unhinted);
  atlas.uploadAll(working);
  plain.uploadAll(unhinted);
  DisplayOrder order(working);
  const int se = atlas.slotEdge();
  glPixelStorei(GL_PACK_ALIGNMENT, 1);  // slot rows are slotEdge() bytes
  const size_t sv = size_t(se) * size_t(se) * size_t(se);
  std::vector<uint8_t> want_s(sv), want_l(sv), got_s(sv), got_l(sv);
  size_t hinted_bytes = 0, plain_bytes = 0, kept_labels = 0;
  // Every dLLO in turn, then the loop's wrap from the last frame back to the first.
  Llo last = s.first;
  for (const Dllo& d : s.deltas) ASSERT_EQ(applyDllo(last, d), ApplyStatus::kOk);
  const Dllo wrap = differenceLlo(last, s.first);
  std::vector<const Dllo*> steps;
  for (const Dllo& d : s.deltas) steps.push_back(&d);
  steps.push_back(&wrap);
  for (size_t k = 0; k <= steps.size(); ++k) {
    SCOPED_TRACE("step " + std::to_string(k));
    if (k > 0) {
      ApplyChanges ch, ch_plain;
      ASSERT_EQ(applyDllo(working, *steps[k - 1], &ch), ApplyStatus::kOk);
      ASSERT_EQ(applyDllo(unhinted, *steps[k - 1], &ch_plain), ApplyStatus::kOk);
      ASSERT_EQ(ch.borders.size(), ch.leaves.size());
      for (const BorderChange& b : ch.borders) kept_labels += b.labels_in_place;
      order.replaceSubtrees(working, ch.roots);
      hinted_bytes += atlas.uploadChanged(working, ch.leaves, ch.border_roots, ch.borders);
      plain_bytes += plain.uploadChanged(unhinted, ch_plain.leaves, ch_plain.roots);
    }
    for (uint32_t i = 0; i < working.nodeSlots(); ++i) {
      const LloNode& n = working.node(i);
      if (n.kind != NodeKind::kBrick) continue;
      working.copyBoxClamped(working.nodeOrigin(n) - 1, glm::ivec3(se), want_s.data(), want_l.data());
      const glm::ivec3 at = atlas.slotCell(n.brick) * se;
      glGetTextureSubImage(atlas.samples(), 0, at.x, at.y, at.z, se, se, se, GL_RED, GL_UNSIGNED_BYTE, GLsizei(sv),
                           got_s.data());
      glGetTextureSubImage(atlas.labels(), 0, at.x, at.y, at.z, se, se, se, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                           GLsizei(sv), got_l.data());
      ASSERT_EQ(got_s, want_s) << "samples of the brick at node " << i;
      ASSERT_EQ(got_l, want_l) << "labels of the brick at node " << i;
    }
    const DisplayOrder fresh(working);
    for (int c = 0; c < 8; ++c) {
      const auto &a = order.parallel(c), &b = fresh.parallel(c);
      ASSERT_EQ(a.size(), b.size());
      for (size_t j = 0; j < a.size(); ++j) {
        ASSERT_EQ(a[j].node, b[j].node) << "class " << c << " entry " << j;
        ASSERT_EQ(a[j].cell, b[j].cell) << "class " << c << " entry " << j;
      }
    }
  }
  EXPECT_GT(kept_labels, 0u);  // the contrast changes intensities, not labels
  EXPECT_LT(hinted_bytes * 2, plain_bytes);
}

}  // namespace
}  // namespace microsim
