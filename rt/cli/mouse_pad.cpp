#include "rt/cli/mouse_pad.h"

#include <algorithm>
#include <cmath>

namespace microsim {

namespace {
constexpr int kSide = 480;  // the pad window [pixels]
}

class MousePad::Hand final : public bench::Integrator {
 public:
  explicit Hand(MousePad& pad) : pad_(pad) {}
  void limits(glm::dvec3& lo, glm::dvec3& hi) const noexcept override {
    lo = glm::dvec3(-kHalfMm);
    hi = glm::dvec3(kHalfMm);
  }
  void act(const bench::HandAction& a, double t, double len, int64_t) noexcept override {
    glm::dvec3 at, v;
    bench::handTarget(a, t, len, at, v);
    pad_.want_x_.store(at.x);
    pad_.want_y_.store(at.y);
    pad_.want_z_.store(at.z);
    pad_.want_buttons_.store(bench::handButtons(a, t, len));
  }

 private:
  MousePad& pad_;
};

MousePad::MousePad(Who who) : who_(who) {
  WindowSpec spec;
  spec.width = spec.height = kSide;
  spec.title = who == kEmulated ? "microsim probe-test: mouse (scripted)" : "microsim probe-test: move the mouse here";
  window_ = GlContext::createWindow(spec);
  window_->warpCursor(glm::dvec2(kSide / 2.0));
  pump();
}

std::unique_ptr<Probe> MousePad::makeProbe() { return std::make_unique<MouseProbe>(input_, glm::dvec3(-kHalfMm), glm::dvec3(kHalfMm)); }

std::unique_ptr<bench::Integrator> MousePad::makeIntegrator() { return std::make_unique<Hand>(*this); }

void MousePad::pump() {
  const glm::ivec2 fb = window_->framebufferSize();
  const glm::dvec2 size(std::max(1, fb.x), std::max(1, fb.y));
  if (who_ == kEmulated) {
    const glm::dvec2 px((want_x_.load() / kHalfMm * 0.5 + 0.5) * size.x, (0.5 - want_y_.load() / kHalfMm * 0.5) * size.y);
    window_->warpCursor(glm::clamp(px, glm::dvec2(0.0), size - 1.0));
    const double steps = std::round((want_z_.load() - z_mm_) / kWheelMm);
    if (steps != 0.0) window_->injectScroll(steps);
  }
  window_->pollEvents();
  window_->present({});
  const glm::dvec2 p = window_->cursorPos();
  z_mm_ = std::clamp(z_mm_ + window_->takeScroll() * kWheelMm, -kHalfMm, kHalfMm);
  input_.x_mm.store((p.x / size.x - 0.5) * 2.0 * kHalfMm);
  input_.y_mm.store((0.5 - p.y / size.y) * 2.0 * kHalfMm);
  input_.z_mm.store(z_mm_);
  uint32_t b = (window_->leftButtonDown() ? kButtonCut : 0u) | (window_->rightButtonDown() ? kButtonClutch : 0u);
  if (who_ == kEmulated) b |= want_buttons_.load();
  input_.buttons.store(b);
  input_.connected.store(!window_->closeRequested());
}

}  // namespace microsim
