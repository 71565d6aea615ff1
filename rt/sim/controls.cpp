#include "rt/sim/controls.h"

#include <array>
#include <utility>

namespace microsim {

void ControlQueue::push(const ControlCommand& c) {
  const std::lock_guard<std::mutex> lock(mutex_);
  pending_.push_back(c);
}

std::vector<ControlCommand> ControlQueue::take() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(pending_, {});
}

std::optional<ControlCommand> commandForKey(const GlContext::KeyPress& k) {
  using K = GlContext::Key;
  const int code = int(k.key);
  if (code >= int(K::k1) && code <= int(K::k9)) return ControlCommand{Command::kToggleLabel, code - int(K::k0)};
  switch (k.key) {
    case K::kP:
    case K::kSpace: return ControlCommand{Command::kTogglePause};
    case K::kR:
      // Shift+R, so that a stray key never throws a trainee's work away.
      if (k.shift) return ControlCommand{Command::kReset};
      return std::nullopt;
    case K::k0: return ControlCommand{Command::kShowAll};
    case K::kV: return ControlCommand{Command::kToggleProjection};
    case K::kPlus: return ControlCommand{Command::kZoom, 0, 1.0 / kZoomStep};
    case K::kMinus: return ControlCommand{Command::kZoom, 0, kZoomStep};
    case K::kPageDown: return ControlCommand{Command::kFocus, 0, kFocusStepMm};
    case K::kPageUp: return ControlCommand{Command::kFocus, 0, -kFocusStepMm};
    case K::kLeft: return ControlCommand{Command::kMove, 0, -kMoveStepMm, 0.0};
    case K::kRight: return ControlCommand{Command::kMove, 0, kMoveStepMm, 0.0};
    case K::kUp: return ControlCommand{Command::kMove, 0, 0.0, kMoveStepMm};
    case K::kDown: return ControlCommand{Command::kMove, 0, 0.0, -kMoveStepMm};
    case K::kHome: return ControlCommand{Command::kViewHome};
    case K::kH:
    case K::kF1: return ControlCommand{Command::kToggleHelp};
    case K::kU: return ControlCommand{Command::kToggleHud};
    case K::kF12: return ControlCommand{Command::kScreenshot};
    case K::kF11: return ControlCommand{Command::kToggleFullscreen, k.shift ? 1 : 0};
    case K::kB: return ControlCommand{Command::kBlackBoxDump};
    case K::kT: return ControlCommand{Command::kNextTool};
    case K::kI: return ControlCommand{Command::kToggleIrrigation};
    default: return std::nullopt;
  }
}

std::span<const KeyHelp> keyHelp() {
  static constexpr std::array<KeyHelp, 17> kHelp{{
      {"P, Space", "pause / resume (the probe goes safe: no force, no cut)"},
      {"Shift+R", "reset the scene to the session's start"},
      {"1 .. 9", "hide / show that tissue label (planning)"},
      {"0", "show every tissue"},
      {"V", "perspective / parallel view"},
      {"+ / -, Ctrl+wheel", "zoom in / out"},
      {"PgDn / PgUp, Shift+wheel", "focus deeper / shallower"},
      {"arrows, right drag", "move the microscope"},
      {"Home", "microscope back to the scenario's view"},
      {"mouse, left button", "with --device mouse: the tool, and cut"},
      {"T", "the next instrument on the scenario's tray"},
      {"I", "irrigation on / off (rinse at the tip; the aspirator takes it up)"},
      {"H, F1", "this help"},
      {"U", "HUD on / off"},
      {"F11, Shift+F11", "the microscope window, the console: full screen or back"},
      {"F12", "screenshot of each window"},
      {"B", "black-box dump of the last haptic ticks"},
  }};
  return kHelp;
}

}  // namespace microsim
