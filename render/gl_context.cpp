#include "render/gl_context.h"

#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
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

namespace {
int g_glfw_users = 0;  // windows open: GLFW is terminated with the last

void glfwUse() {
  if (g_glfw_users == 0 && !glfwInit())
    throw GlError("GLFW cannot initialise (no X display? run under xvfb-run, or use --headless)");
  ++g_glfw_users;
}
void glfwRelease() {
  if (--g_glfw_users == 0) glfwTerminate();
}
GlContext* owner(GLFWwindow* w) { return static_cast<GlContext*>(glfwGetWindowUserPointer(w)); }
}  // namespace

std::vector<std::string> GlContext::monitorNames() {
  glfwUse();
  int n = 0;
  GLFWmonitor** ms = glfwGetMonitors(&n);
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) {
    const char* name = glfwGetMonitorName(ms[i]);
    names.emplace_back(name ? name : "?");
  }
  glfwRelease();
  return names;
}

std::vector<MonitorRect> GlContext::monitorWorkAreas() {
  glfwUse();
  int n = 0;
  GLFWmonitor** ms = glfwGetMonitors(&n);
  std::vector<MonitorRect> areas;
  for (int i = 0; i < n; ++i) {
    MonitorRect r;
    glfwGetMonitorWorkarea(ms[i], &r.x, &r.y, &r.w, &r.h);
    areas.push_back(r);
  }
  glfwRelease();
  return areas;
}

glm::ivec2 GlContext::position() const {
  glm::ivec2 p(0);
  if (window_) glfwGetWindowPos(window_, &p.x, &p.y);
  return p;
}

void GlContext::setPosition(glm::ivec2 at) {
  if (window_) glfwSetWindowPos(window_, at.x, at.y);
}

int GlContext::frameSize() const {
  int l = 0, t = 0, r = 0, b = 0;
  if (window_) glfwGetWindowFrameSize(window_, &l, &t, &r, &b);
  return std::max({l, t, r, b});
}

std::unique_ptr<GlContext> GlContext::createWindow(int width, int height, const std::string& title, bool visible) {
  return createWindow(WindowSpec{.width = width, .height = height, .title = title, .visible = visible});
}

std::unique_ptr<GlContext> GlContext::createWindow(const WindowSpec& spec) {
  glfwUse();
  GLFWmonitor* monitor = nullptr;
  if (spec.monitor >= 0 || spec.fullscreen) {
    int n = 0;
    GLFWmonitor** ms = glfwGetMonitors(&n);
    const int want = spec.monitor < 0 ? 0 : spec.monitor;
    if (want >= n) {
      glfwRelease();
      throw GlError("window '" + spec.title + "': monitor " + std::to_string(want) + " asked for, but the display has " +
                    std::to_string(n) + " (numbered from 0)");
    }
    monitor = ms[want];
  }
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, spec.visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_STEREO, spec.quad_stereo ? GLFW_TRUE : GLFW_FALSE);
  int w = spec.width, h = spec.height;
  GLFWmonitor* full = spec.fullscreen ? monitor : nullptr;
  if (full) {
    const GLFWvidmode* mode = glfwGetVideoMode(full);
    w = mode->width;
    h = mode->height;
  }
  GLFWwindow* share = spec.share ? spec.share->window_ : nullptr;
  GLFWwindow* win = glfwCreateWindow(w, h, spec.title.c_str(), full, share);
  if (!win) {
    glfwRelease();
    if (spec.quad_stereo)
      throw GlError("window '" + spec.title +
                    "': the GL driver offers no quad-buffered stereo visual (Mesa's llvmpipe has none); use --stereo "
                    "sbs, anaglyph or mono");
    throw GlError("GLFW cannot create an OpenGL 4.5 core window");
  }
  if (monitor && !full) {
    int x = 0, y = 0;
    glfwGetMonitorPos(monitor, &x, &y);
    glfwSetWindowPos(win, x + 40, y + 40);
  }
  glfwMakeContextCurrent(win);
  glfwSwapInterval(0);
  std::unique_ptr<GlContext> c(new GlContext);
  c->kind_ = Kind::kWindow;
  c->window_ = win;
  GLboolean st = GL_FALSE;
  glGetBooleanv(GL_STEREO, &st);
  c->stereo_ = st == GL_TRUE;
  glfwSetWindowUserPointer(win, c.get());
  installCallbacks(win);
  return c;
}

void GlContext::installCallbacks(GLFWwindow* win) {
  glfwSetScrollCallback(win, [](GLFWwindow* w, double dx, double dy) {
    GlContext* c = owner(w);
    if (c->listener_) c->listener_->onScroll(dx, dy);
    if (!c->listener_ || !c->listener_->wantsMouse()) c->scroll_ += dy;
  });
  glfwSetKeyCallback(win, [](GLFWwindow* w, int key, int scancode, int action, int mods) {
    GlContext* c = owner(w);
    if (c->listener_) c->listener_->onKey(key, scancode, action, mods);
    if (action == GLFW_RELEASE || key == GLFW_KEY_UNKNOWN) return;
    if (c->listener_ && c->listener_->wantsKeyboard()) return;
    c->presses_.push_back({Key(key), (mods & GLFW_MOD_SHIFT) != 0});
  });
  glfwSetCharCallback(win, [](GLFWwindow* w, unsigned cp) {
    if (GlContext* c = owner(w); c->listener_) c->listener_->onChar(cp);
  });
  glfwSetMouseButtonCallback(win, [](GLFWwindow* w, int b, int a, int m) {
    if (GlContext* c = owner(w); c->listener_) c->listener_->onMouseButton(b, a, m);
  });
  glfwSetCursorEnterCallback(win, [](GLFWwindow* w, int e) {
    if (GlContext* c = owner(w); c->listener_) c->listener_->onCursorEnter(e != 0);
  });
  glfwSetWindowFocusCallback(win, [](GLFWwindow* w, int f) {
    if (GlContext* c = owner(w); c->listener_) c->listener_->onFocus(f != 0);
  });
}

std::vector<GlContext::KeyPress> GlContext::takeKeyPresses() { return std::exchange(presses_, {}); }

Image GlContext::readBackBuffer() const {
  Image img;
  if (!window_) return img;
  const glm::ivec2 fb = framebufferSize();
  img.width = fb.x;
  img.height = fb.y;
  img.rgba.resize(size_t(fb.x) * size_t(fb.y) * 4);
  std::vector<uint8_t> rows(img.rgba.size());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glReadBuffer(stereo_ ? GL_BACK_LEFT : GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, fb.x, fb.y, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  const size_t row = size_t(fb.x) * 4;
  for (int y = 0; y < fb.y; ++y)
    std::copy_n(rows.data() + size_t(fb.y - 1 - y) * row, row, img.rgba.data() + size_t(y) * row);
  for (size_t i = 3; i < img.rgba.size(); i += 4) img.rgba[i] = 255;
  return img;
}

GlContext::~GlContext() {
  if (window_) {
    glfwDestroyWindow(window_);
    glfwRelease();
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

void GlContext::setFullscreen(bool on, int monitor) {
  if (!window_ || on == fullscreen()) return;
  if (!on) {
    glfwSetWindowMonitor(window_, nullptr, windowed_x_, windowed_y_, windowed_w_, windowed_h_, GLFW_DONT_CARE);
    return;
  }
  int n = 0;
  GLFWmonitor** ms = glfwGetMonitors(&n);
  if (n == 0) return;
  GLFWmonitor* m = ms[monitor >= 0 && monitor < n ? monitor : 0];
  glfwGetWindowPos(window_, &windowed_x_, &windowed_y_);
  glfwGetWindowSize(window_, &windowed_w_, &windowed_h_);
  const GLFWvidmode* mode = glfwGetVideoMode(m);
  glfwSetWindowMonitor(window_, m, 0, 0, mode->width, mode->height, mode->refreshRate);
}

bool GlContext::fullscreen() const { return window_ && glfwGetWindowMonitor(window_) != nullptr; }

bool GlContext::closeRequested() const { return window_ && glfwWindowShouldClose(window_); }

bool GlContext::keyDown(Key k) const {
  if (!window_) return false;
  static_assert(int(Key::kPlus) == GLFW_KEY_EQUAL && int(Key::kF12) == GLFW_KEY_F12 && int(Key::kHome) == GLFW_KEY_HOME);
  return glfwGetKey(window_, int(k)) == GLFW_PRESS;
}

bool GlContext::leftButtonDown() const {
  if (listener_ && listener_->wantsMouse()) return false;
  return window_ && glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
}

bool GlContext::rightButtonDown() const {
  if (listener_ && listener_->wantsMouse()) return false;
  return window_ && glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
}

bool GlContext::ctrlDown() const {
  return window_ && (glfwGetKey(window_, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS ||
                     glfwGetKey(window_, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS);
}

bool GlContext::shiftDown() const {
  return window_ && (glfwGetKey(window_, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                     glfwGetKey(window_, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS);
}

glm::dvec2 GlContext::cursorPos() const {
  glm::dvec2 p(0.0);
  if (window_) glfwGetCursorPos(window_, &p.x, &p.y);
  return p;
}

double GlContext::takeScroll() { return std::exchange(scroll_, 0.0); }

void GlContext::warpCursor(glm::dvec2 px) {
  if (window_) glfwSetCursorPos(window_, px.x, px.y);
}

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
