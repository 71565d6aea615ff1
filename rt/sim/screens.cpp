#include "rt/sim/screens.h"

#include <algorithm>
#include <cstdio>

#include "imgui.h"
#include "render/gl_util.h"
#include "render/image.h"
#include "render/ui_layer.h"
#include "scene/error.h"

namespace microsim {
namespace {
// The supervisor view alone over the console's area (no panels: --no-hud, or a
// caller that draws none).
void drawViewOnly(const WindowRect& area, void* tex, glm::ivec2 size) {
  ImGui::SetNextWindowPos(ImVec2(float(area.at.x), float(area.at.y)));
  ImGui::SetNextWindowSize(ImVec2(float(area.size.x), float(area.size.y)));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::Begin("supervisor view", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoBackground |
                   ImGuiWindowFlags_NoSavedSettings);
  const float s = std::min(float(area.size.x) / float(size.x), float(area.size.y) / float(size.y));
  ImGui::Image(tex, ImVec2(float(size.x) * s, float(size.y) * s), ImVec2(0, 1), ImVec2(1, 0));
  ImGui::End();
  ImGui::PopStyleVar();
}
}  // namespace

StereoMode parseStereoMode(const std::string& s, const std::string& field) {
  if (s == "sbs") return StereoMode::kSideBySide;
  if (s == "anaglyph") return StereoMode::kAnaglyph;
  if (s == "quad") return StereoMode::kQuad;
  if (s == "mono") return StereoMode::kMono;
  throw InputError(field, "'" + s + "' is not a stereo mode: sbs, anaglyph, quad or mono");
}

namespace {
glm::ivec2 sizeOption(const std::string& text, const std::string& option, glm::ivec2 lo) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < lo.x || h < lo.y || w > 8192 ||
      h > 8192)
    throw InputError(option, "'" + text + "' is not a size WxH with W >= " + std::to_string(lo.x) + " and H >= " +
                                 std::to_string(lo.y) + " (at most 8192)");
  return {w, h};
}
}  // namespace

DisplayConfig withOverrides(DisplayConfig d, const DisplayOverrides& o) {
  if (!o.layout.empty()) {
    if (o.layout != "dual" && o.layout != "single")
      throw InputError("--layout", "'" + o.layout + "' is not a layout: dual (two windows) or single (one)");
    d.single_window = o.layout == "single";
  }
  if (!o.stereo.empty()) d.stereo = parseStereoMode(o.stereo, "--stereo");
  if (!o.eye_size.empty()) d.eye = sizeOption(o.eye_size, "--eye-size", {16, 16});
  if (!o.console_size.empty()) d.console = sizeOption(o.console_size, "--console-size", {320, 240});
  if (o.microscope_monitor >= 0) d.microscope_monitor = o.microscope_monitor;
  if (o.console_monitor >= 0) d.console_monitor = o.console_monitor;
  if (!o.fullscreen.empty()) {
    if (o.fullscreen != "microscope" && o.fullscreen != "console" && o.fullscreen != "both" && o.fullscreen != "none")
      throw InputError("--fullscreen", "'" + o.fullscreen + "' is not one of microscope, console, both, none");
    d.microscope_fullscreen = o.fullscreen == "microscope" || o.fullscreen == "both";
    d.console_fullscreen = o.fullscreen == "console" || o.fullscreen == "both";
  }
  if (o.no_hud) d.hud = false;
  if (o.render_scale != 0.0) {
    if (!(o.render_scale >= 0.25 && o.render_scale <= 1.0)) throw InputError("--render-scale", "must be in 0.25..1");
    d.render_scale = o.render_scale;
  }
  return d;
}

const char* stereoModeName(StereoMode m) {
  switch (m) {
    case StereoMode::kSideBySide: return "sbs";
    case StereoMode::kAnaglyph: return "anaglyph";
    case StereoMode::kQuad: return "quad";
    case StereoMode::kMono: return "mono";
  }
  return "?";
}

Screens::Screens(const DisplayConfig& cfg, glm::ivec2 supervisor) : cfg_(cfg) {
  const bool quad = cfg.stereo == StereoMode::kQuad;
  const int eyes_w = cfg.eye.x * (cfg.stereo == StereoMode::kSideBySide ? 2 : 1);
  WindowSpec m;
  m.title = cfg.single_window ? "microsim: microscope | supervisor console" : "microsim: microscope";
  m.width = eyes_w + (cfg.single_window ? cfg.console.x : 0);
  m.height = cfg.single_window ? std::max(cfg.eye.y, cfg.console.y) : cfg.eye.y;
  m.monitor = cfg.microscope_monitor;
  m.fullscreen = cfg.microscope_fullscreen;
  m.quad_stereo = quad;
  micro_ = GlContext::createWindow(m);
  titles_.push_back(m.title);
  if (quad && !micro_->stereo())
    throw GlError("--stereo quad: the window has no quad-buffered stereo visual on this GL driver (" +
                  micro_->describe() + "); use --stereo sbs, anaglyph or mono");
  scale_ = cfg.render_scale > 0.0 ? cfg.render_scale
           : micro_->describe().find("llvmpipe") != std::string::npos ? 0.5
                                                                        : 1.0;
  micro_comp_ = std::make_unique<EyeCompositor>();
  super_view_ = std::make_unique<DisplayTexture>(supervisor.x, supervisor.y);
  micro_ui_ = std::make_unique<UiLayer>(*micro_);
  if (!cfg.single_window) {
    WindowSpec c;
    c.title = "microsim: supervisor console";
    c.width = cfg.console.x;
    c.height = cfg.console.y;
    c.monitor = cfg.console_monitor;
    c.fullscreen = cfg.console_fullscreen;
    c.share = micro_.get();
    console_ = GlContext::createWindow(c);
    titles_.push_back(c.title);
    console_comp_ = std::make_unique<EyeCompositor>();
    console_ui_ = std::make_unique<UiLayer>(*console_);
    micro_->makeCurrent();
  }
  // Both in sight where no window manager places them (render/window_placement.h): the
  // console beside the microscope, else on the next monitor, else below it.
  const std::vector<MonitorRect> areas = GlContext::monitorWorkAreas();
  const WindowPlacement at = placeWindows(m.width, m.height, cfg.console.x, cfg.console.y, areas, cfg.microscope_monitor,
                                          cfg.console_monitor, micro_->frameSize());
  if (!cfg.microscope_fullscreen) micro_->setPosition({at.microscope.x, at.microscope.y});
  if (console_ && !cfg.console_fullscreen) console_->setPosition({at.console.x, at.console.y});
}

std::vector<glm::ivec2> Screens::windowPositions() const {
  std::vector<glm::ivec2> p{micro_->position()};
  if (console_) p.push_back(console_->position());
  return p;
}

Screens::~Screens() {
  // Each layer and compositor goes with its own context current.
  if (console_) {
    console_ui_.reset();  // makes its window current
    console_comp_.reset();
  }
  micro_->makeCurrent();
  micro_ui_.reset();
  micro_->makeCurrent();
  super_view_.reset();
  micro_comp_.reset();
  console_.reset();
  micro_.reset();
}

bool Screens::poll() {
  const bool a = micro_->pollEvents();  // GLFW processes every window's events here
  return a && (!console_ || !console_->closeRequested());
}

std::vector<GlContext::KeyPress> Screens::takeKeyPresses() {
  std::vector<GlContext::KeyPress> k = micro_->takeKeyPresses();
  if (console_) {
    const std::vector<GlContext::KeyPress> c = console_->takeKeyPresses();
    k.insert(k.end(), c.begin(), c.end());
  }
  return k;
}

WindowRect Screens::microscopeArea() const {
  const glm::ivec2 fb = micro_->framebufferSize();
  if (cfg_.single_window) return {{0, 0}, {std::max(16, fb.x - cfg_.console.x), fb.y}};
  return {{0, 0}, fb};
}

WindowRect Screens::consoleArea() const {
  if (cfg_.single_window) {
    const glm::ivec2 fb = micro_->framebufferSize();
    const int x = std::max(16, fb.x - cfg_.console.x);
    return {{x, 0}, {fb.x - x, fb.y}};
  }
  return {{0, 0}, console_->framebufferSize()};
}

glm::ivec2 Screens::eyeSize() const {
  const WindowRect a = microscopeArea();
  glm::ivec2 e = a.size;
  if (cfg_.stereo == StereoMode::kSideBySide) e.x /= 2;
  return glm::max(e, glm::ivec2(16));
}

glm::ivec2 Screens::eyeRenderSize() const {
  return glm::max(glm::ivec2(glm::round(glm::dvec2(eyeSize()) * scale_)), glm::ivec2(16));
}

glm::dvec2 Screens::cursorInEye() const {
  glm::dvec2 p = micro_->cursorPos();
  const glm::ivec2 e = eyeSize();
  if (cfg_.stereo == StereoMode::kSideBySide && p.x >= e.x) p.x -= e.x;  // the right eye's half
  // In the rendered eye's pixels (the camera's).
  return glm::clamp(p * (glm::dvec2(eyeRenderSize()) / glm::dvec2(e)), glm::dvec2(0.0), glm::dvec2(eyeRenderSize() - 1));
}

std::vector<std::string> Screens::presentMicroscope(GLuint left, GLuint right, GLuint supervisor,
                                                    ScreenContent* content, const std::string& shot) {
  std::vector<std::string> files;
  const bool panels = content && cfg_.hud;
  const glm::ivec2 fb = micro_->framebufferSize();
  EyeCompositor::clearWindow(fb, micro_->stereo());
  const WindowRect area = microscopeArea();
  micro_comp_->draw(cfg_.stereo, left, right ? right : left, area, fb, micro_->stereo());
  micro_ui_->beginFrame();
  if (panels) {
    const glm::ivec2 e = eyeSize();
    if (cfg_.stereo == StereoMode::kSideBySide) {
      content->drawHud({area.at, e}, 0);
      content->drawHud({{area.at.x + e.x, area.at.y}, e}, 1);
    } else {
      content->drawHud(area, 0);
    }
  }
  if (cfg_.single_window) {
    super_view_->copyFrom(supervisor);  // a band of it changes every frame
    void* view = UiLayer::textureId(super_view_->texture());
    if (panels) content->drawConsole(consoleArea(), view, super_view_->size());
    else drawViewOnly(consoleArea(), view, super_view_->size());
  }
  micro_ui_->endFrame();
  if (!shot.empty()) {
    files.push_back(shot + "microscope.png");
    writePng(files.back(), micro_->readBackBuffer());
  }
  micro_->swapBuffers();
  return files;
}

std::vector<std::string> Screens::presentConsole(GLuint supervisor, ScreenContent* content, const std::string& shot) {
  std::vector<std::string> files;
  if (!console_) return files;
  const bool panels = content && cfg_.hud;
  super_view_->copyFrom(supervisor);  // a band of it changes every frame
  void* view = UiLayer::textureId(super_view_->texture());
  gl::finish();  // the supervisor texture is complete before the other context samples it
  console_->makeCurrent();
  EyeCompositor::clearWindow(console_->framebufferSize(), false);
  console_ui_->beginFrame();
  if (panels) content->drawConsole(consoleArea(), view, super_view_->size());
  else drawViewOnly(consoleArea(), view, super_view_->size());
  console_ui_->endFrame();
  if (!shot.empty()) {
    files.push_back(shot + "console.png");
    writePng(files.back(), console_->readBackBuffer());
  }
  console_->swapBuffers();
  micro_->makeCurrent();
  return files;
}

void Screens::toggleFullscreen(int window) {
  GlContext& w = window == 1 && console_ ? *console_ : *micro_;
  const int monitor = window == 1 && console_ ? cfg_.console_monitor : cfg_.microscope_monitor;
  w.setFullscreen(!w.fullscreen(), monitor);
}

void Screens::setTitles(const std::string& microscope, const std::string& console) {
  micro_->setTitle(microscope);
  titles_[0] = microscope;
  if (console_) {
    console_->setTitle(console);
    titles_[1] = console;
  }
}

std::vector<glm::ivec2> Screens::windowSizes() const {
  std::vector<glm::ivec2> s{micro_->framebufferSize()};
  if (console_) s.push_back(console_->framebufferSize());
  return s;
}

}  // namespace microsim
