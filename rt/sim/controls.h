#pragma once
// The one layer every input goes through: keys in either window, the console's
// buttons, the GPIO pedals and tests all become ControlCommands in a ControlQueue,
// which the simulator applies once a frame on the main thread (pause and reset reach
// the haptic thread through its lock-free switches). Tests drive the simulator through
// the queue without a display. The key table here is also the help overlay's text.
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "render/gl_context.h"

namespace microsim {

enum class Command {
  kTogglePause,       // the probe to its safe state (no force, no cut) and back
  kReset,             // the scene back to the session's start (the LLO, bit for bit)
  kToggleLabel,       // hide or show label `label` in both views (planning mode)
  kShowAll,           // every label shown again
  kToggleProjection,  // the trainee's view: perspective <-> parallel
  kZoom,              // field of view times `amount` (< 1 magnifies)
  kFocus,             // the focal point `amount` mm deeper along the view (negative: shallower)
  kMove,              // the microscope `amount`, `amount2` mm across the view (right, up)
  kViewHome,          // the microscope back to the scenario's view
  kToggleHelp,        // the help overlay (the keys below)
  kToggleHud,         // the trainee's HUD on or off
  kScreenshot,        // one PNG per window, now
  kBlackBoxDump,      // the haptic black box to a file
  kNextTool,          // the next instrument on the scenario's tray
  kToggleFullscreen,  // `label` 0: the microscope window, 1: the console, full screen or back
  kToggleIrrigation,  // the rinse on or off (as the irrigation pedal, scene/fluid/)
};

struct ControlCommand {
  Command what;
  int label = 0;
  double amount = 0.0, amount2 = 0.0;
};

// Commands waiting for the main thread. push() from any thread but the haptic one
// (takes a lock, may allocate); take() on the main thread, once a frame.
class ControlQueue {
 public:
  void push(const ControlCommand& c);
  std::vector<ControlCommand> take();

 private:
  std::mutex mutex_;
  std::vector<ControlCommand> pending_;
};

// The microscope's steps per key press (and per pedal press).
inline constexpr double kZoomStep = 1.25;      // field of view divided or multiplied
inline constexpr double kFocusStepMm = 2.0;
inline constexpr double kMoveStepMm = 2.0;

// What a key does in the simulator's windows; nothing for keys it does not use.
std::optional<ControlCommand> commandForKey(const GlContext::KeyPress& k);

// The help overlay's lines: keys, what they do.
struct KeyHelp {
  const char* keys;
  const char* what;
};
std::span<const KeyHelp> keyHelp();

}  // namespace microsim
