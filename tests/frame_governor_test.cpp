// The frame-time governor on fake frame times: a frame costs a fixed part plus a part in
// proportion to the pixels drawn (fixed + k s^2 ms at scale s), as a software rasteriser's
// do. Each figure here is worked from that model, not from the governor's own output.
#include <gtest/gtest.h>

#include <cmath>

#include "render/frame_governor.h"

namespace microsim {
namespace {

constexpr double kBudget = 1000.0 / 30.0;

struct Load {
  double fixed_ms, per_area_ms;
  double at(double s) const { return fixed_ms + per_area_ms * s * s; }
  // The largest scale whose frame fits the budget: fixed + k s^2 = budget.
  double fits() const { return std::sqrt((kBudget - fixed_ms) / per_area_ms); }
};

// Runs `frames` frames of a scene that changes every frame (a cut going on).
void run(FrameGovernor& g, const Load& load, int frames, int* changes_after = nullptr, int after = 0) {
  const uint64_t before = g.stats().changes;
  for (int i = 0; i < frames; ++i) {
    if (changes_after && i == after) *changes_after = int(g.stats().changes - before);
    const double s = g.scale();
    g.frameDone(load.at(s), s, true);
  }
  if (changes_after) *changes_after = int(g.stats().changes - before) - *changes_after;
}

TEST(FrameGovernor, StaysAtFullScaleWhereFramesAreCheap) {
  FrameGovernor g;
  run(g, {2.0, 6.0}, 900);  // 8 ms a frame at full scale: a GPU
  EXPECT_EQ(g.scale(), 1.0);
  EXPECT_EQ(g.stats().changes, 0u);
  EXPECT_EQ(g.stats().min_scale, 1.0);
}

TEST(FrameGovernor, GoesDownToWhatFitsTheBudgetAndHoldsItWithoutFlicker) {
  const Load llvmpipe{8.0, 90.0};  // 98 ms at full scale; fits at 0.53
  FrameGovernor g;
  int late_changes = 0;
  run(g, llvmpipe, 900, &late_changes, 300);  // 30 s; judged over the last 20
  const double s = g.scale();
  EXPECT_LE(llvmpipe.at(s), kBudget) << "scale " << s;
  EXPECT_GE(s, llvmpipe.fits() - 2 * FrameGovernor::kStep) << "more than two steps under what fits";
  // Steady load, steady scale: at most one step up and back in 20 s (a probe of the
  // next step that did not fit), not a flicker.
  EXPECT_LE(late_changes, 2);
  // Within half a second of the start it is under budget (the first frames at full
  // scale are what it measures).
  FrameGovernor h;
  int over = 0;
  for (int i = 0; i < 15; ++i) {
    const double sc = h.scale();
    h.frameDone(llvmpipe.at(sc), sc, true);
  }
  for (int i = 0; i < 60; ++i) {
    const double sc = h.scale();
    over += llvmpipe.at(sc) > kBudget;
    h.frameDone(llvmpipe.at(sc), sc, true);
  }
  EXPECT_EQ(over, 0);
}

TEST(FrameGovernor, ComesBackUpWhenTheLoadFalls) {
  FrameGovernor g;
  run(g, {8.0, 90.0}, 300);
  ASSERT_LT(g.scale(), 0.6);
  run(g, {2.0, 12.0}, 300);  // the cut ends, the view is small again: 14 ms at full scale
  EXPECT_EQ(g.scale(), 1.0);
}

TEST(FrameGovernor, RespectsItsFloorAndSaysSoOnce) {
  GovernorConfig c;
  c.min_scale = 0.25;
  FrameGovernor g(c);
  int warnings = 0;
  for (int i = 0; i < 600; ++i) {
    const double s = g.scale();
    g.frameDone(Load{30.0, 200.0}.at(s), s, true);  // even 0.25 costs 42.5 ms
    warnings += g.takeFloorWarning();
  }
  EXPECT_EQ(g.scale(), 0.25);
  EXPECT_EQ(g.stats().min_scale, 0.25);
  EXPECT_EQ(warnings, 1);
  EXPECT_GT(g.stats().at_floor, 500u);
}

TEST(FrameGovernor, ASceneThatStopsChangingSettlesAtFullScaleAndResumesOnTheNextChange) {
  FrameGovernor g;
  const Load load{8.0, 90.0};
  run(g, load, 300);
  const double governed = g.scale();
  ASSERT_LT(governed, 1.0);
  int frames_to_settle = 0;
  while (!g.settled() && frames_to_settle < 100) {
    const double s = g.scale();
    g.frameDone(2.0, s, false);  // nothing to redraw: a cheap frame
    ++frames_to_settle;
  }
  EXPECT_TRUE(g.settled());
  EXPECT_EQ(g.scale(), 1.0);
  EXPECT_LE(frames_to_settle * kBudget, 1000.0) << "the picture is not full quality within 1 s";
  g.frameDone(load.at(1.0), 1.0, false);  // the settled picture's own frame: not a load it governs
  EXPECT_EQ(g.scale(), 1.0);
  g.frameDone(3.0, 1.0, true);  // a cut: back to the governed scale at once
  EXPECT_FALSE(g.settled());
  EXPECT_EQ(g.scale(), governed);
}

TEST(FrameGovernor, OffKeepsItsScale) {
  GovernorConfig c;
  c.enabled = false;
  c.max_scale = 0.5;  // --governor off --render-scale 0.5
  FrameGovernor g(c);
  run(g, {8.0, 90.0}, 300);
  EXPECT_EQ(g.scale(), 0.5);
  EXPECT_EQ(g.stats().changes, 0u);
  EXPECT_DOUBLE_EQ(g.stats().p50(), 0.5);
}

}  // namespace
}  // namespace microsim
