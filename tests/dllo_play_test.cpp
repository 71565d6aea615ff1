#include <gtest/gtest.h>

#include "render/brick_atlas.h"
#include "render/display_order.h"
#include "render/dllo_player.h"
#include "rt/sim/view_setup.h"
#include "scene/dllo_encode.h"
#include "scene/phantom.h"
#include "tests/gl_test_support.h"

namespace microsim {
namespace {

// Either atlas layout, and the dense renderer: each player is held to the picture of
// a fresh renderer of its kind (with copied borders).
TEST(DlloPlayback, EveryFrameLooksLikeItsOwnLlo) {
  test::glContext();
  const std::pair<Proxies, AtlasBorders> kinds[] = {
      {Proxies::kRegions, AtlasBorders::kCopied}, {Proxies::kRegions, AtlasBorders::kNone}, {Proxies::kDense, AtlasBorders::kCopied}};
  for (const auto& [proxies, borders] : kinds) {
    const std::string tag = proxies == Proxies::kDense ? "_dense" : borders == AtlasBorders::kNone ? "_borderless" : "";
    SCOPED_TRACE("player" + tag);
    const Volume4D v = makeBolusPhantom(64, 8);
    const LloParams p{8, 0.0, 0};
    const DlloSeries s = encode4d(v, p, 0);
    TransferFunction tf = TransferFunction::parse(
        R"({"intensity": [[0,0,0,0,0],[60,0.6,0.5,0.5,0.02],[120,0.9,0.8,0.8,0.1],[255,1,0.3,0.2,0.9]]})", "tf");
    ViewArgs a;
    a.size = "128x128";
    const Camera cam = makeCamera(a, s.first.meta());
    const double step = stepMm(a, s.first.meta());
    DlloPlayer player(s, tf, borders, proxies);
    FrameTarget target(cam.width, cam.height);
    // The player's picture against that of frame k's own LLO, drawn fresh.
    auto expectPlayerShows = [&](int k, const std::string& what) {
      player.draw(cam, step, target);
      const Image played = target.read();
      const Llo own = encodeLlo(v.frame(k - 1), p);
      OctantRenderer fresh(own, proxies);  // copied borders; classifying as the player does
      fresh.setTransferFunction(own, tf);
      fresh.draw(own, cam, {}, step, target);
      test::expectSimilar(played, target.read(), 35.0, what + tag);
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
    // Seeking back, every step on the way played: reverse steps, less than a whole
    // upload, and that frame again, exactly.
    const size_t whole = player.renderer().wholeUploadBytes(player.working());
    const StepStats back = player.seek(3);
    EXPECT_TRUE(player.lastSeekStepped());
    EXPECT_GT(back.bytes_uploaded, 0u);
    EXPECT_LT(back.bytes_uploaded, whole);
    EXPECT_TRUE(differenceLlo(player.working(), encodeLlo(v.frame(2), p)).nodes.empty());
    expectPlayerShows(3, "dllo_seek3");
    player.seek(s.frames());  // forwards again over recorded steps
    expectPlayerShows(s.frames(), "dllo_seek_last");
    // Looping wraps to the first frame with one dLLO step (LLO_N against LLO1), not a
    // rebuild: less than a whole upload, and the first frame's picture.
    player.seek(s.frames());
    const StepStats wrap = player.step(true);
    EXPECT_EQ(player.frame(), 1);
    EXPECT_FALSE(player.wrap().nodes.empty());
    EXPECT_GT(wrap.bytes_uploaded, 0u);
    EXPECT_LT(wrap.bytes_uploaded, player.renderer().wholeUploadBytes(player.working()));
    expectPlayerShows(1, "dllo_wrap");
    EXPECT_EQ(player.working().decode().samples, encodeLlo(v.frame(0), p).decode().samples);
  }
}
// Frames of fresh noise in half the volume change half the bricks each step, so going
// back five steps would send more than a rebuild: the player rebuilds from LLO1 then,
// and steps back for one; both land on the frame's own tree and picture.
TEST(DlloPlayback, SeekingBackStepsOrRebuildsWhicheverSendsLess) {
  test::glContext();
  Volume4D v;
  v.count = 6;
  v.frame = [](int k) {
    Volume f;
    f.source = "noise";
    f.dims = glm::ivec3(32);
    f.samples.resize(f.voxelCount());
    for (size_t i = 0; i < f.samples.size(); ++i) {
      const bool moving = i % 32 < 16;  // x < 16
      f.samples[i] = uint8_t(40 + voxelHash(uint32_t(i), moving ? uint32_t(k) : 0u, 7u, 1) % 150);
    }
    return f;
  };
  const LloParams p{8, 0.0, 0};
  const DlloSeries s = encode4d(v, p, 0);
  DlloPlayer player(s, TransferFunction());
  player.seek(6);
  const StepStats far = player.seek(1);
  EXPECT_FALSE(player.lastSeekStepped());
  EXPECT_EQ(far.bytes_uploaded, player.renderer().bytesUploadedTotal());  // a whole upload
  EXPECT_TRUE(differenceLlo(player.working(), s.first).nodes.empty());
  player.seek(6);
  player.seek(5);
  EXPECT_TRUE(player.lastSeekStepped());
  EXPECT_TRUE(differenceLlo(player.working(), encodeLlo(v.frame(4), p)).nodes.empty());
  ViewArgs a;
  a.size = "64x64";
  const Camera cam = makeCamera(a, s.first.meta());
  FrameTarget target(cam.width, cam.height);
  player.draw(cam, 1.0, target);
  const Image stepped = target.read();
  const Llo own = encodeLlo(v.frame(4), p);
  OctantRenderer fresh(own);
  fresh.setTransferFunction(own, TransferFunction());
  fresh.draw(own, cam, {}, 1.0, target);
  test::expectSimilar(stepped, target.read(), 35.0, "dllo_noise_back5");
}

// The exact check under the pictures: after every step (the loop's wrap and the
// reverse steps of seeking back included), with the border hints the dLLO gives, each
// brick's atlas slot holds its leaf and a border equal to its neighbours' voxels
// (samples and labels), and the display-order arrays equal a fresh pre-traversal; all
// while sending less than without the hints. A borderless atlas fed the same steps
// holds each brick alone in its slot and sends less still.
TEST(DlloPlayback, AfterEveryStepEachSlotHoldsItsBrickAndItsNeighboursBorder) {
  test::glContext();
  const DlloSeries s = encode4d(makeBolusPhantom(64, 8), {8, 0.0, 0}, 0);
  ASSERT_TRUE(s.first.meta().has_labels);
  Llo working = s.first, unhinted = s.first, borderless = s.first;
  BrickAtlas atlas(working), plain(unhinted), bare(borderless, AtlasBorders::kNone);
  atlas.uploadAll(working);
  plain.uploadAll(unhinted);
  bare.uploadAll(borderless);
  size_t bare_bytes = 0;
  DisplayOrder order(working);
  size_t hinted_bytes = 0, plain_bytes = 0, kept_labels = 0;
  // Every dLLO in turn (recording the reverse ones), the loop's wrap from the last
  // frame back to the first, every dLLO again, then the reverse dLLOs back to frame 1.
  Llo last = s.first;
  for (const Dllo& d : s.deltas) ASSERT_EQ(applyDllo(last, d), ApplyStatus::kOk);
  const Dllo wrap = differenceLlo(last, s.first);
  std::vector<Dllo> back(s.deltas.size());
  std::vector<const Dllo*> steps;
  std::vector<Dllo*> record;
  for (size_t k = 0; k < s.deltas.size(); ++k) {
    steps.push_back(&s.deltas[k]);
    record.push_back(&back[k]);
  }
  steps.push_back(&wrap);
  for (const Dllo& d : s.deltas) steps.push_back(&d);
  for (size_t k = back.size(); k-- > 0;) steps.push_back(&back[k]);
  record.resize(steps.size(), nullptr);
  for (size_t k = 0; k <= steps.size(); ++k) {
    SCOPED_TRACE("step " + std::to_string(k));
    if (k > 0) {
      ApplyChanges ch, ch_plain;
      ASSERT_EQ(applyDllo(working, *steps[k - 1], &ch, record[k - 1]), ApplyStatus::kOk);
      ASSERT_EQ(applyDllo(unhinted, *steps[k - 1], &ch_plain), ApplyStatus::kOk);
      ApplyChanges ch_bare;
      ASSERT_EQ(applyDllo(borderless, *steps[k - 1], &ch_bare), ApplyStatus::kOk);
      bare_bytes += bare.uploadChanged(borderless, ch_bare.leaves, ch_bare.border_roots, ch_bare.borders);
      ASSERT_EQ(ch.borders.size(), ch.leaves.size());
      for (const BorderChange& b : ch.borders) kept_labels += b.labels_in_place;
      order.replaceSubtrees(working, ch.roots);
      hinted_bytes += atlas.uploadChanged(working, ch.leaves, ch.border_roots, ch.borders);
      plain_bytes += plain.uploadChanged(unhinted, ch_plain.leaves, ch_plain.roots);
    }
    test::expectSlotsHoldTheirBricks(working, atlas);
    test::expectSlotsHoldTheirBricks(borderless, bare);
    if (HasFatalFailure()) return;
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
  EXPECT_TRUE(differenceLlo(working, s.first).nodes.empty());  // back at frame 1
  EXPECT_GT(kept_labels, 0u);  // the contrast changes intensities, not labels
  EXPECT_LT(hinted_bytes * 2, plain_bytes);
  EXPECT_LT(bare_bytes, hinted_bytes);
}

}  // namespace
}  // namespace microsim
