#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "imgui.h"
#include "render/gl_context.h"
#include "render/image.h"
#include "render/ui_layer.h"
#include "rt/sim/simulator.h"
#include "tests/gl_test_support.h"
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

// The two windows' Dear ImGui layers, the console's frame drawn last (as at 10 Hz it
// often is), go in either order and leave no ImGui context current: a layer's
// destructor once put back the context it had just destroyed, the next session's
// CreateContext counted an allocation in that freed memory, and Mesa crashed in
// glfwDestroyWindow a session later (CI, under load).
TEST(Screens, TheWindowsImGuiLayersGoWithoutLeavingAFreedContextCurrent) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X server (the test command runs these under xvfb-run)";
  for (bool console_first : {true, false}) {
    WindowSpec m;
    m.width = m.height = 64;
    auto micro = GlContext::createWindow(m);
    WindowSpec c = m;
    c.share = micro.get();
    auto console = GlContext::createWindow(c);
    auto micro_ui = std::make_unique<UiLayer>(*micro);
    auto console_ui = std::make_unique<UiLayer>(*console);
    for (auto [win, ui] : {std::pair{micro.get(), micro_ui.get()}, std::pair{console.get(), console_ui.get()}}) {
      win->makeCurrent();
      ui->beginFrame();
      ImGui::Text("frame");
      ui->endFrame();
    }
    EXPECT_NE(ImGui::GetCurrentContext(), nullptr) << "the console's frame left its context current";
    if (console_first) console_ui.reset();
    micro_ui.reset();
    console_ui.reset();
    EXPECT_EQ(ImGui::GetCurrentContext(), nullptr) << (console_first ? "console first" : "microscope first");
    console.reset();
    micro.reset();
  }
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

// The frame-time governor in a window: the drill cuts for a second and a half, then the
// hand lifts it out of the view and rests. While the scene changes the eyes may be drawn
// coarser (as the frames' cost asks, on this machine); once it has rested, the picture
// settles at full scale, the loop's own last frame at the eyes' full size, the same as
// a fresh full-quality picture of that state.
TEST(Screens, TheGovernedPictureSettlesToFullQualityWhenTheCutsStop) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X server (the test command runs these under xvfb-run)";
  test::TempDir dir;
  std::ofstream(dir.file("probe.json")) << R"({"max_force_n": 4.0, "waypoints": [
    {"position_mm": [136, 118, 200], "speed_mm_s": 40},
    {"position_mm": [136, 118, 182], "speed_mm_s": 40},
    {"position_mm": [136, 118, 166], "speed_mm_s": 8, "cut": true, "dwell_s": 1.5},
    {"position_mm": [136, 118, 400], "speed_mm_s": 400, "dwell_s": 2.5}]})";
  SimOptions o = windowed();
  o.probe_script = dir.file("probe.json");
  o.seconds = 0.0;  // to the script's end
  o.display.eye_size = "320x320";
  o.display.stereo = "mono";  // one eye: the fresh picture is of the microscope's own camera
  const SimResult r = runSimulation(o);
  ASSERT_TRUE(r.render.governed);
  const FrameGovernor::Stats& g = r.render.governor;
  EXPECT_GE(g.settles, 1u);
  EXPECT_EQ(r.render.render_scale, 1.0) << "the last frame was not drawn at full scale";
  EXPECT_LE(g.last_change_to_settle_s, 1.0);
  // The loop's last frame is the eyes' full size, and the picture a fresh draw gives.
  EXPECT_EQ(r.microscope_live.width, 320);
  EXPECT_EQ(r.microscope_live.height, 320);
  test::expectSimilar(r.microscope_live, r.microscope, 45.0, "governor_settled_vs_fresh");
  std::printf("governor: %llu frames, scale p50 %.3f, min %.3f, %llu changes, settled %.2f s after the last change\n",
              (unsigned long long)g.frames, g.p50(), g.min_scale, (unsigned long long)g.changes, g.last_change_to_settle_s);
  // Off: the display's fixed scale throughout (0.5 on llvmpipe, 1 on a GPU).
  o.governor.enabled = false;
  const SimResult off = runSimulation(o);
  EXPECT_FALSE(off.render.governed);
  EXPECT_EQ(off.render.governor.changes, 0u);
  EXPECT_EQ(off.render.governor.min_scale, off.render.render_scale);
}

}  // namespace
}  // namespace microsim
