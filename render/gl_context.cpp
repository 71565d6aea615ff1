#include "render/gl_context.h"

#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <utility>

#include <cstdlib>
#include <stdexcept>

namespace microsim {
namespace {

EGLDisplay surfacelessOrDefaultDisplay(std::string& tried) {
  auto getPlatformDisplay =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (getPlatformDisplay) {
    EGLDisplay d = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
    tried += " surfaceless(Mesa)";
    // GPU drivers without Mesa's platform: the first EGL device.
    auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    if (queryDevices) {
      EGLDeviceEXT devs[8];
      EGLint n = 0;
      if (queryDevices(8, devs, &n) && n > 0) {
        for (EGLint i = 0; i < n; ++i) {
          d = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devs[i], nullptr);
          if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
        }
      }
      tried += " device";
    }
  }
  EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
  tried += " default";
  return EGL_NO_DISPLAY;
}

}  // namespace

std::unique_ptr<GlContext> GlContext::createHeadless() {
  std::string tried;
  EGLDisplay dpy = surfacelessOrDefaultDisplay(tried);
  if (dpy == EGL_NO_DISPLAY) throw GlError("no EGL display (tried:" + tried + ")");
  if (!eglBindAPI(EGL_OPENGL_API)) throw GlError("EGL cannot bind the OpenGL API");
  // Surfaceless contexts need no surface type; take any OpenGL config, or none at
  // all where EGL_KHR_no_config_context allows it.
  const EGLint cfg_attr[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0, EGL_NONE};
  EGLConfig cfg = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(dpy, cfg_attr, &cfg, 1, &n) || n < 1) cfg = nullptr;  // EGL_NO_CONFIG_KHR
  const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                             EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attr);
  if (ctx == EGL_NO_CONTEXT) throw GlError("EGL cannot create an OpenGL 4.5 core context");
  if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx))
    throw GlError("EGL cannot make a surfaceless context current");
  std::unique_ptr<GlContext> c(new GlContext);
  c->kind_ = Kind::kHeadlessEgl;
  c->egl_display_ = dpy;
  c->egl_context_ = ctx;
  return c;
}

std::unique_ptr<GlContext> GlContext::createWindow(int width, int height, const std::string& title, bool visible) {
  if (!glfwInit()) throw GlError("GLFW cannot initialise (no X display? run under xvfb-run, or use --headless)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  GLFWwindow* w = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!w) {
    glfwTerminate();
    throw GlError("GLFW cannot create an OpenGL 4.5 core window");
  }
  glfwMakeContextCurrent(w);
  glfwSwapInterval(0);
  std::unique_ptr<GlContext> c(new GlContext);
  c->kind_ = Kind::kWindow;
  c->window_ = w;
  glfwSetWindowUserPointer(w, c.get());
  glfwSetScrollCallback(w, [](GLFWwindow* win, double, double dy) {
    static_cast<GlContext*>(glfwGetWindowUserPointer(win))->scroll_ += dy;
  });
  return c;
}

GlContext::~GlContext() {
  if (window_) {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  if (egl_display_) {
    eglMakeCurrent(egl_display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(egl_display_, egl_context_);
    // No eglTerminate: the display is shared by every context of the process.
  }
}

void GlContext::makeCurrent() {
  if (window_) glfwMakeContextCurrent(window_);
  else eglMakeCurrent(egl_display_, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_context_);
}

void GlContext::swapBuffers() {
  if (window_) glfwSwapBuffers(window_);
}

bool GlContext::pollEvents() {
  if (!window_) return true;
  glfwPollEvents();
  return !glfwWindowShouldClose(window_);
}

bool GlContext::keyDown(Key k) const {
  if (!window_) return false;
  int key = GLFW_KEY_UNKNOWN;
  switch (k) {
    case Key::kEscape: key = GLFW_KEY_ESCAPE; break;
    case Key::kSpace: key = GLFW_KEY_SPACE; break;
    case Key::kLeft: key = GLFW_KEY_LEFT; break;
    case Key::kRight: key = GLFW_KEY_RIGHT; break;
    case Key::kHome: key = GLFW_KEY_HOME; break;
    case Key::kL: key = GLFW_KEY_L; break;
    case Key::kB: key = GLFW_KEY_B; break;
    case Key::kP: key = GLFW_KEY_P; break;
    case Key::kN: key = GLFW_KEY_N; break;
    case Key::kPlus: key = GLFW_KEY_EQUAL; break;  // the + key without shift
    case Key::kMinus: key = GLFW_KEY_MINUS; break;
  }
  return glfwGetKey(window_, key) == GLFW_PRESS;
}

bool GlContext::leftButtonDown() const {
  return window_ && glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
}

glm::dvec2 GlContext::cursorPos() const {
  glm::dvec2 p(0.0);
  if (window_) glfwGetCursorPos(window_, &p.x, &p.y);
  return p;
}

double GlContext::takeScroll() { return std::exchange(scroll_, 0.0); }

void GlContext::setTitle(const std::string& title) {
  if (window_) glfwSetWindowTitle(window_, title.c_str());
}

glm::ivec2 GlContext::framebufferSize() const {
  glm::ivec2 s(0);
  if (window_) glfwGetFramebufferSize(window_, &s.x, &s.y);
  return s;
}

void GlContext::present(std::span<const Tile> tiles) {
  if (!window_) return;
  const glm::ivec2 fb = framebufferSize();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, fb.x, fb.y);
  glClearColor(0.05f, 0.05f, 0.06f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  // GL's window origin is the bottom left; tiles are placed from the top left.
  for (const Tile& t : tiles)
    glBlitNamedFramebuffer(t.framebuffer, 0, 0, 0, t.size.x, t.size.y, t.at.x, fb.y - t.at.y - t.size.y, t.at.x + t.size.x,
                           fb.y - t.at.y, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glfwSwapBuffers(window_);
}

std::string GlContext::describe() const {
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "?") + " / OpenGL " + (v ? v : "?");
}

}  // namespace microsim
