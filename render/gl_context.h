#pragma once
// An OpenGL 4.5 core context: headless through EGL (EGL_PLATFORM_SURFACELESS_MESA
// with Mesa's llvmpipe, or the default/device display on a GPU driver), or a GLFW
// window (needs an X server; under CI, xvfb-run). The renderers draw into their own
// framebuffer objects, so the same code runs in both. Setup and render thread only:
// the context is current on the thread that created it.
#include <glm/glm.hpp>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/image.h"
#include "render/window_placement.h"

struct GLFWwindow;

namespace microsim {

class GlContext;

// How a window is made: its size, title and place, and what its GL context shares.
struct WindowSpec {
  int width = 640, height = 480;  // [pixels]; a full-screen window takes the monitor's mode instead
  std::string title = "microsim";
  bool visible = true;
  int monitor = -1;          // -1: where the window manager puts it; else an index into the monitors
  bool fullscreen = false;   // on `monitor` (the primary one when -1)
  bool quad_stereo = false;  // a quad-buffered stereo visual (GLFW_STEREO); a GlError where there is none
  const GlContext* share = nullptr;  // share textures and buffers with this context's
};

// What a window's events are told to besides the context's own key queue (the Dear
// ImGui layer, render/ui_layer.h). Main thread, from pollEvents().
class WindowListener {
 public:
  virtual ~WindowListener() = default;
  virtual void onKey(int key, int scancode, int action, int mods) = 0;
  virtual void onChar(unsigned codepoint) = 0;
  virtual void onMouseButton(int button, int action, int mods) = 0;
  virtual void onScroll(double dx, double dy) = 0;
  virtual void onCursorEnter(bool entered) = 0;
  virtual void onFocus(bool focused) = 0;
  // True while the listener wants the keyboard or mouse to itself (a text field, a
  // button under the pointer): the context's key queue and pointer skip those events.
  virtual bool wantsKeyboard() const = 0;
  virtual bool wantsMouse() const = 0;
};

class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class GlContext {
 public:
  enum class Kind { kHeadlessEgl, kWindow };
  // Throws GlError with what was tried when no context can be made.
  static std::unique_ptr<GlContext> createHeadless();
  static std::unique_ptr<GlContext> createWindow(int width, int height, const std::string& title, bool visible = true);
  static std::unique_ptr<GlContext> createWindow(const WindowSpec& spec);
  // The monitors GLFW sees (initialising GLFW; main thread): count, and each one's name.
  static std::vector<std::string> monitorNames();
  // Each monitor's work area (its size less task bars and docks), the primary first.
  static std::vector<MonitorRect> monitorWorkAreas();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  Kind kind() const noexcept { return kind_; }
  GLFWwindow* window() const noexcept { return window_; }
  void makeCurrent();
  void swapBuffers();
  std::string describe() const;  // GL_RENDERER and GL_VERSION

  // Window input and output, so that callers need no GLFW or GL calls of their own.
  // Main thread, window contexts only (a headless context has no events: pollEvents()
  // returns true, the rest report nothing pressed).
  // Values are GLFW's key codes (letters and digits are their ASCII capitals).
  enum class Key : int {
    kSpace = 32, kMinus = 45, k0 = 48, k1, k2, k3, k4, k5, k6, k7, k8, k9, kPlus = 61,  // the + key without shift
    kA = 65, kB = 66, kF = 70, kH = 72, kI = 73, kL = 76, kN = 78, kO = 79, kP = 80, kR = 82, kS = 83, kT = 84, kU = 85, kV = 86,
    kEscape = 256, kTab = 258, kRight = 262, kLeft = 263, kDown = 264, kUp = 265, kPageUp = 266, kPageDown = 267,
    kHome = 268, kF1 = 290, kF11 = 300, kF12 = 301,
  };
  struct KeyPress {
    Key key;
    bool shift = false;
  };
  // Processes pending window events; false once the window has been asked to close.
  bool pollEvents();
  bool closeRequested() const;  // the window's close button (or Alt+F4) was used
  // Full screen on `monitor` (-1: the one it is on, else the primary), or back to the
  // window it was; the framebuffer size changes by the next pollEvents().
  void setFullscreen(bool on, int monitor = -1);
  bool fullscreen() const;
  bool keyDown(Key k) const;
  // The keys pressed since the last call, in order (auto-repeat included), less those a
  // listener wanted for itself.
  std::vector<KeyPress> takeKeyPresses();
  void setListener(WindowListener* l) noexcept { listener_ = l; }
  bool stereo() const noexcept { return stereo_; }  // a quad-buffered visual
  bool leftButtonDown() const;
  bool rightButtonDown() const;
  bool ctrlDown() const;
  bool shiftDown() const;
  glm::dvec2 cursorPos() const;  // [pixels from the window's top left]
  // Mouse-wheel steps since the last call (positive: away from the user).
  double takeScroll();
  // For a program that plays the user (probe-test's emulated integrator): moves the
  // pointer over the window (a real pointer warp, which the window system reports as a
  // move), and adds wheel steps as if scrolled.
  void warpCursor(glm::dvec2 px);
  void injectScroll(double steps) noexcept { scroll_ += steps; }
  void setTitle(const std::string& title);
  glm::ivec2 framebufferSize() const;
  // The window's client area on the screen, and moving it there (a window manager may
  // place it otherwise); the decoration's widest side [pixels], 0 without a manager.
  glm::ivec2 position() const;
  void setPosition(glm::ivec2 at);
  int frameSize() const;
  // One framebuffer's colour, `size` pixels from its origin, placed `at` pixels from
  // the window's top left.
  struct Tile {
    unsigned framebuffer;
    glm::ivec2 size, at;
  };
  // Clears the window to a dark grey, copies the tiles in, and swaps.
  void present(std::span<const Tile> tiles);
  // Reads the back buffer of the window's default framebuffer (before a swap), row 0
  // at the top; the current context must be this one.
  Image readBackBuffer() const;

 private:
  GlContext() = default;
  static void installCallbacks(GLFWwindow* w);
  double scroll_ = 0.0;
  std::vector<KeyPress> presses_;
  WindowListener* listener_ = nullptr;
  bool stereo_ = false;
  int windowed_x_ = 0, windowed_y_ = 0, windowed_w_ = 0, windowed_h_ = 0;  // to go back from full screen
  Kind kind_ = Kind::kHeadlessEgl;
  void* egl_display_ = nullptr;
  void* egl_context_ = nullptr;
  GLFWwindow* window_ = nullptr;
};

}  // namespace microsim
