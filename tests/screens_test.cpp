#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "render/image.h"
#include "rt/sim/simulator.h"
#include "tests/test_support.h"

// The simulator in its real windows (GLFW on the X server the tests run under: Xvfb in
// CI), driven through the control queue as the keys drive it.
namespace microsim {
namespace {

const std::string kConfig = std::string(MICROSIM_SOURCE_DIR) + "/config";

SimOptions windowed() {
  SimOptions o;
  o.scenario = kConfig + "/scenarios/phantom.json";
  o.headless = false;
  o.realtime.enable = false;
  o.seconds = 6.0;  // frames, not seconds, pace the toggles: a few even under ASan
  return o;
}

// Under an X server with no window manager (Xvfb) both windows opened at (0, 0), the
// console over the microscope, so that the mouse probe's clicks landed on the console.
// Now: beside it where both fit; where they cannot (the defaults on 1280x1024), below
// it and on the screen.
TEST(Screens, BothWindowsAreInSightWhereNoWindowManagerPlacesThem) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X server (the test command runs these under xvfb-run)";
  SimOptions o = windowed();
  o.seconds = 1.0;
  o.display.eye_size = "320x320";  // side by side: 640 wide
  o.display.console_size = "600x400";
  const SimResult small = runSimulation(o);
  ASSERT_EQ(small.window_positions.size(), 2u);
  EXPECT_EQ(small.window_positions[0], glm::ivec2(0, 0));
  EXPECT_EQ(small.window_positions[1], glm::ivec2(640, 0)) << "the console is not beside the microscope";
  SimOptions d = windowed();
  d.seconds = 1.0;
  const SimResult big = runSimulation(d);
  ASSERT_EQ(big.window_positions.size(), 2u);
  const int screen_h = 1024;  // scripts/test.sh's Xvfb screen
  EXPECT_EQ(big.window_positions[1].x, 0);
  EXPECT_GT(big.window_positions[1].y, 0) << "the console over the microscope again";
  EXPECT_LE(big.window_positions[1].y + big.window_sizes[1].y, screen_h);
}

TEST(Screens, FullScreenAndBackAndTheEyesFollowTheWindow) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X server (the test command runs these under xvfb-run)";
  test::TempDir dir;
  SimOptions o = windowed();
  o.screenshot_dir = dir.file("shots");
  o.on_frame = [](const FrameView& f, ControlQueue& q) {
    if (f.frame == 2) q.push({Command::kToggleFullscreen, 0});  // F11
  };
  const SimResult full = runSimulation(o);
  ASSERT_EQ(full.window_sizes.size(), 2u);
  const glm::ivec2 w = full.window_sizes[0];
  EXPECT_NE(w, glm::ivec2(1280, 640)) << "still the default window";
  // The eyes follow the new size: side by side, each half the window, same aspect.
  const Camera& cam = full.microscope_camera;
  EXPECT_NEAR(double(cam.width) / double(cam.height), double(w.x / 2) / double(w.y), 0.02);
  const Image shot = readPng(dir.file("shots/microscope.png"));
  EXPECT_EQ(shot.width, w.x);
  EXPECT_EQ(shot.height, w.y);
  // And back: F11 again gives the window it was.
  o.on_frame = [](const FrameView& f, ControlQueue& q) {
    if (f.frame == 2 || f.frame == 4) q.push({Command::kToggleFullscreen, 0});
  };
  const SimResult back = runSimulation(o);
  EXPECT_EQ(back.window_sizes[0], glm::ivec2(1280, 640));
  EXPECT_EQ(back.microscope_camera.width * 2 * back.window_sizes[0].y, back.microscope_camera.height * back.window_sizes[0].x);
}

}  // namespace
}  // namespace microsim
