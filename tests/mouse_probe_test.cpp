// The mouse as a probe: its velocity from the pointer's moves, worked from the moves.
#include <gtest/gtest.h>

#include "devices/mouse_probe.h"

namespace microsim {
namespace {

// The pointer moves 1 mm along x every 33 ms (a 30 Hz window's events: 30.3 mm/s) while
// the loop reads at 1 kHz: every tick between moves reads that speed, not 30 mm/s x 33 on
// the tick of a move and 0 on the 32 others; held still, it reads 0 within two intervals.
TEST(MouseProbe, VelocityComesFromThePointersMovesNotFromEachTick) {
  MouseInput in;
  MouseProbe p(in, glm::dvec3(-100.0), glm::dvec3(100.0));
  ProbeState s;
  const int64_t ms = 1000000;
  double lo = 1e9, hi = -1e9;
  for (int64_t t = 0; t < 1000; ++t) {
    if (t % 33 == 0) in.x_mm.store(double(t / 33));
    ASSERT_EQ(p.read(s, t * ms), IoStatus::kOk);
    if (t >= 66) {
      lo = std::min(lo, s.velocity_mm_s.x);
      hi = std::max(hi, s.velocity_mm_s.x);
    }
    EXPECT_EQ(s.velocity_mm_s.y, 0.0);
  }
  EXPECT_NEAR(lo, 1000.0 / 33.0, 1e-6);
  EXPECT_NEAR(hi, 1000.0 / 33.0, 1e-6);
  // Held still: the speed goes to 0 once two intervals pass without a move.
  for (int64_t t = 1000; t < 1100; ++t) ASSERT_EQ(p.read(s, t * ms), IoStatus::kOk);
  EXPECT_EQ(s.velocity_mm_s.x, 0.0);
}

}  // namespace
}  // namespace microsim
