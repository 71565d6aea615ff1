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

struct GLFWwindow;

namespace microsim {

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
  enum class Key { kEscape, kSpace, kLeft, kRight, kHome, kL, kB, kP, kN, kPlus, kMinus };
  // Processes pending window events; false once the window has been asked to close.
  bool pollEvents();
  bool keyDown(Key k) const;
  bool leftButtonDown() const;
  glm::dvec2 cursorPos() const;  // [pixels from the window's top left]
  // Mouse-wheel steps since the last call (positive: away from the user).
  double takeScroll();
  void setTitle(const std::string& title);
  glm::ivec2 framebufferSize() const;
  // One framebuffer's colour, `size` pixels from its origin, placed `at` pixels from
  // the window's top left.
  struct Tile {
    unsigned framebuffer;
    glm::ivec2 size, at;
  };
  // Clears the window to a dark grey, copies the tiles in, and swaps.
  void present(std::span<const Tile> tiles);

 private:
  GlContext() = default;
  double scroll_ = 0.0;
  Kind kind_ = Kind::kHeadlessEgl;
  void* egl_display_ = nullptr;
  void* egl_context_ = nullptr;
  GLFWwindow* window_ = nullptr;
};

}  // namespace microsim
