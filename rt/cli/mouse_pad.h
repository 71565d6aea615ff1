#pragma once
// The mouse at the integrator's bench (probe-test --device mouse): a window over which
// the pointer is the probe. Across the window is x (right: +), up it is y (up: +), the
// wheel is z (away: +, 2 mm a step), over a 120 mm cube centred on 0; the left button
// is cut, the right clutch. A person moves the mouse as the prompts ask; with a script
// the bench's emulated integrator warps the pointer and turns the wheel instead (so CI
// runs the window system's real pointer path under Xvfb). Main thread, except the
// integrator's act() (the bench loop's thread), which only stores where to go.
#include <atomic>
#include <memory>

#include "devices/mouse_probe.h"
#include "render/gl_context.h"
#include "rt/bench/integrator.h"

namespace microsim {

class MousePad {
 public:
  enum Who { kPerson, kEmulated };
  static constexpr double kHalfMm = 60.0, kWheelMm = 2.0;
  explicit MousePad(Who who);  // opens the window (throws GlError without a display)
  bool emulated() const noexcept { return who_ == kEmulated; }
  std::unique_ptr<Probe> makeProbe();
  std::unique_ptr<bench::Integrator> makeIntegrator();
  // Main thread, often (every few ms while a step runs): the integrator's pointer
  // moves, the window's events, and the pointer into the probe's input.
  void pump();

 private:
  class Hand;
  Who who_;
  std::unique_ptr<GlContext> window_;
  MouseInput input_;
  double z_mm_ = 0.0;
  // The emulated hand's wish (written by act() on the loop thread).
  std::atomic<double> want_x_{0.0}, want_y_{0.0}, want_z_{0.0};
  std::atomic<uint32_t> want_buttons_{0};
};

}  // namespace microsim
