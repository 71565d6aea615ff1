#pragma once
// An OpenGL 4.5 core context: headless through EGL (EGL_PLATFORM_SURFACELESS_MESA
// with Mesa's llvmpipe, or the default/device display on a GPU driver), or a GLFW
// window (needs an X server; under CI, xvfb-run). The renderers draw into their own
// framebuffer objects, so the same code runs in both. Setup and render thread only:
// the context is current on the thread that created it.
#include <memory>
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

 private:
  GlContext() = default;
  Kind kind_ = Kind::kHeadlessEgl;
  void* egl_display_ = nullptr;
  void* egl_context_ = nullptr;
  GLFWwindow* window_ = nullptr;
};

}  // namespace microsim
