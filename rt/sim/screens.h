#pragma once
// The simulator's screens: the microscope window (the stereo pair for a stereoscope,
// red-cyan, quad-buffered or mono, with the trainee's HUD) and the supervisor console
// (the instructor's wider view and panels), as two windows that may each go on a
// chosen monitor, full screen or not; or both in one window (--layout single). The
// console's context shares the microscope's textures, so the supervisor view rendered
// once is shown there without a copy back to the CPU. Main (render) thread; setup and
// resizing allocate, a frame's present allocates inside Dear ImGui only.
#include <memory>
#include <string>
#include <vector>

#include "render/gl_context.h"
#include "render/screen_compose.h"

namespace microsim {

class UiLayer;

struct DisplayConfig {
  bool single_window = false;                 // --layout single
  StereoMode stereo = StereoMode::kSideBySide;
  glm::ivec2 eye{640, 640};                   // each eye's view [pixels]
  glm::ivec2 console{1280, 720};              // the console window (or area, single)
  int microscope_monitor = -1, console_monitor = -1;  // -1: the window manager's choice
  bool microscope_fullscreen = false, console_fullscreen = false;
  bool hud = true;                            // the HUD and the console's panels (--no-hud: views only)
  // The eyes are rendered at this fraction of their size on the window and scaled up
  // (linear filtering); 0: 0.5 on a software rasteriser (llvmpipe), 1 on a GPU.
  double render_scale = 0.0;
};

// The command line's say over the scenario's DisplayConfig: empty or negative fields
// leave the scenario's value.
struct DisplayOverrides {
  std::string layout;        // --layout dual|single
  std::string stereo;        // --stereo sbs|anaglyph|quad|mono
  std::string eye_size;      // --eye-size WxH
  std::string console_size;  // --console-size WxH
  int microscope_monitor = -1, console_monitor = -1;  // --microscope-monitor N, --console-monitor N
  std::string fullscreen;    // --fullscreen microscope|console|both|none
  double render_scale = 0.0; // --render-scale (0.25..1)
  bool no_hud = false;       // --no-hud
};
// The scenario's display with the overrides applied; InputError naming the option.
DisplayConfig withOverrides(DisplayConfig d, const DisplayOverrides& o);

// What the windows show besides the views: Dear ImGui calls, made by the session
// (rt/sim/session_ui.h) between a window's frame begin and end.
class ScreenContent {
 public:
  virtual ~ScreenContent() = default;
  // Over one eye's area of the microscope window (called once per eye in sbs, so that
  // each eye sees it); `eye` 0 left, 1 right.
  virtual void drawHud(const WindowRect& eye_area, int eye) = 0;
  // The console's area, with the supervisor view as an ImGui texture of `view_size`.
  virtual void drawConsole(const WindowRect& area, void* supervisor_view, glm::ivec2 view_size) = 0;
};

class Screens {
 public:
  // Opens the windows (GlError on failure: no display, a missing monitor, no stereo
  // visual); `supervisor` is the console's view size, `hud` what draws over them.
  Screens(const DisplayConfig& cfg, glm::ivec2 supervisor);
  ~Screens();
  Screens(const Screens&) = delete;
  Screens& operator=(const Screens&) = delete;

  GlContext& gl() noexcept { return *micro_; }  // the rendering context (current between calls)
  // Processes window events; false once either window was asked to close.
  bool poll();
  std::vector<GlContext::KeyPress> takeKeyPresses();
  // Each eye's size now (the microscope area follows the window when it is resized).
  glm::ivec2 eyeSize() const;
  // The size each eye is rendered at: eyeSize() times the render scale.
  glm::ivec2 eyeRenderSize() const;
  double renderScale() const noexcept { return scale_; }
  void setRenderScale(double s) noexcept { scale_ = s; }  // the frame-time governor's pick (render thread)
  bool stereo() const noexcept { return cfg_.stereo != StereoMode::kMono; }
  // Where the pointer is over the microscope view, in one eye's pixels; the mouse
  // probe and the right-drag use it.
  glm::dvec2 cursorInEye() const;
  GlContext& microscopeWindow() noexcept { return *micro_; }
  GlContext* consoleWindow() noexcept { return console_.get(); }

  // Shows a frame in two steps, so that the trainee's view reaches the screen before
  // the instructor's is drawn. presentMicroscope(): the eyes' textures (right may be 0
  // in mono) in the microscope window under the HUD (in the single layout the console
  // too, with `supervisor`), swapped. presentConsole(): the supervisor's view (a band
  // of it new each frame) in the console window, swapped; nothing in the single
  // layout. With `screenshot_prefix`, each writes its window's PNG (PREFIXmicroscope.png,
  // PREFIXconsole.png; "DIR/" gives DIR/microscope.png) from the frame before the swap
  // and returns its path.
  std::vector<std::string> presentMicroscope(GLuint left, GLuint right, GLuint supervisor, ScreenContent* content,
                                             const std::string& screenshot_prefix = {});
  std::vector<std::string> presentConsole(GLuint supervisor, ScreenContent* content,
                                          const std::string& screenshot_prefix = {});
  bool singleWindow() const noexcept { return cfg_.single_window; }
  void setTitles(const std::string& microscope, const std::string& console);
  // Window 0 (the microscope) or 1 (the console; the one window in the single layout)
  // full screen on its configured monitor, or back; the views follow the new size.
  void toggleFullscreen(int window);
  // The windows' framebuffer sizes: microscope, then the console's (when it is a window).
  std::vector<glm::ivec2> windowSizes() const;
  std::vector<glm::ivec2> windowPositions() const;  // on the screen: microscope, console
  const std::vector<std::string>& titles() const noexcept { return titles_; }  // as set, the same order

 private:
  WindowRect microscopeArea() const;
  WindowRect consoleArea() const;
  DisplayConfig cfg_;
  double scale_ = 1.0;
  std::vector<std::string> titles_;
  std::unique_ptr<GlContext> micro_, console_;
  std::unique_ptr<UiLayer> micro_ui_, console_ui_;
  std::unique_ptr<EyeCompositor> micro_comp_, console_comp_;
  std::unique_ptr<DisplayTexture> super_view_;
};

// "sbs", "anaglyph", "quad" or "mono"; an InputError naming `field` otherwise.
StereoMode parseStereoMode(const std::string& s, const std::string& field);
const char* stereoModeName(StereoMode m);

}  // namespace microsim
