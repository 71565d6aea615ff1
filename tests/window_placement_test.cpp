// Where the two windows go where no window manager places them (render/window_placement.h).
#include <gtest/gtest.h>

#include <vector>

#include "render/window_placement.h"

namespace microsim {
namespace {

bool overlap(const MonitorRect& a, const MonitorRect& b) {
  return a.x < b.right() && b.x < a.right() && a.y < b.bottom() && b.y < a.bottom();
}
bool inside(const MonitorRect& r, const MonitorRect& a) {
  return r.x >= a.x && r.y >= a.y && r.right() <= a.right() && r.bottom() <= a.bottom();
}

TEST(WindowPlacement, TheConsoleGoesBesideTheMicroscopeWhenBothFit) {
  const std::vector<MonitorRect> one{{0, 0, 2560, 1440}};
  const WindowPlacement p = placeWindows(1280, 640, 1280, 720, one);
  EXPECT_EQ(p.microscope.x, 0);
  EXPECT_EQ(p.microscope.y, 0);
  EXPECT_EQ(p.console.x, 1280);
  EXPECT_EQ(p.console.y, 0);
  EXPECT_FALSE(overlap(p.microscope, p.console));
  // With a decoration, a gap for both frames.
  EXPECT_EQ(placeWindows(1280, 640, 1200, 720, one, -1, -1, 4).console.x, 4 + 1280 + 8);
}

TEST(WindowPlacement, ElseOnTheNextMonitor) {
  const std::vector<MonitorRect> two{{0, 0, 1280, 1024}, {1280, 0, 1920, 1080}};
  const WindowPlacement p = placeWindows(1280, 640, 1280, 720, two);
  EXPECT_EQ(p.console.x, 1280);
  EXPECT_EQ(p.console.y, 0);
  EXPECT_TRUE(inside(p.console, two[1]));
  // The microscope asked for on the second: the next one wraps to the first.
  const WindowPlacement q = placeWindows(1280, 640, 1280, 720, two, 1);
  EXPECT_TRUE(inside(q.microscope, two[1]));
  EXPECT_EQ(q.console.x, 0);
}

TEST(WindowPlacement, ElseBelowItAndAlwaysWithinTheWorkArea) {
  // Xvfb's 1280x1024 with the defaults: no room beside, no second monitor. Below, but
  // moved up to stay on the screen (the overlap cannot be helped on a screen this small).
  const std::vector<MonitorRect> one{{0, 0, 1280, 1024}};
  const WindowPlacement p = placeWindows(1280, 640, 1280, 720, one);
  EXPECT_EQ(p.console.x, 0);
  EXPECT_EQ(p.console.y, 1024 - 720);
  EXPECT_TRUE(inside(p.console, one[0]));
  // Room below: no overlap.
  const WindowPlacement tall = placeWindows(1280, 640, 1280, 300, one);
  EXPECT_EQ(tall.console.y, 640);
  EXPECT_FALSE(overlap(tall.microscope, tall.console));
  // A task bar along the top: the work area starts under it.
  const std::vector<MonitorRect> bar{{0, 32, 1920, 1048}};
  EXPECT_EQ(placeWindows(800, 600, 800, 600, bar).microscope.y, 32);
}

TEST(WindowPlacement, MonitorsAskedForAreKept) {
  const std::vector<MonitorRect> two{{0, 0, 1280, 1024}, {1280, 0, 1920, 1080}};
  // The console asked for on the microscope's monitor: below it there, not on the next.
  const WindowPlacement p = placeWindows(1280, 640, 1280, 300, two, 0, 0);
  EXPECT_TRUE(inside(p.console, two[0]));
  EXPECT_EQ(p.console.y, 640);
  // On another monitor: at its corner.
  const WindowPlacement q = placeWindows(640, 480, 640, 480, two, 0, 1);
  EXPECT_EQ(q.console.x, 1280);
  // Monitors that are not there fall back to the primary; none at all leaves (0, 0).
  EXPECT_TRUE(inside(placeWindows(640, 480, 640, 480, two, 7).microscope, two[0]));
  EXPECT_EQ(placeWindows(640, 480, 640, 480, {}).console.x, 0);
}

}  // namespace
}  // namespace microsim
