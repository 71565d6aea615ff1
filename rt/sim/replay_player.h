#pragma once
// Replay with a timeline (microsim replay FILE, in a window): the recorded session
// re-run through the same haptic step on a replay thread, paced to the session's own
// time at 0.25x to 8x, and drawn by the render loop as it was live (microscope and
// supervisor views, the tool). The timeline's controls: pause, speed, seek forward
// (the steps run at full speed up to the time asked for) and back (the view is put
// back to the start and the steps run again from there: the state is the sum of its
// ticks), and the next flagged event (over a force limit, a touch of the vessel, a
// fault). Window keys: space pause, + and - speed, right/left 5 s on/back, N next
// event, Home the start. Tests drive the same controls through ReplayControl, headless.
// The calling thread owns GL and the window; throws InputError for a bad recording.
#include <atomic>
#include <functional>
#include <string>

#include "rt/sim/replay.h"

namespace microsim {

// The timeline's controls and where it is: any thread.
struct ReplayControl {
  std::atomic<bool> paused{false};
  std::atomic<double> speed{1.0};       // 0.25 .. 8 (clamped)
  std::atomic<double> seek_s{-1.0};     // a request: go to this session time [s]; taken and set back to -1
  std::atomic<double> position_s{0.0};  // the last tick replayed [s]
  std::atomic<bool> finished{false};    // every tick replayed
};

struct ReplayPlayerOptions {
  bool headless = false;     // EGL offscreen (tests); the window otherwise
  bool exit_at_end = true;   // a window: close at the end (false: stay, paused at the end, until closed)
  double from_s = 0.0;       // start watching here (what comes before runs at full speed)
  double speed = 1.0;
  bool audio = true;         // a window: play the session's sound (rt/audio/sound_thread.h)
  ReplayControl* control = nullptr;  // nullptr: its own, driven by the keys
  // Main thread, once a frame, after the keys: a test's hook to drive the controls.
  std::function<void(ReplayControl&)> on_frame;
};

struct ReplayPlayerResult {
  ReplayResult replay;                 // as replaySession's, for the whole session
  std::string render_llo_checksum;     // the view's LLO at the end (equal to replay.llo_checksum)
  uint64_t frames = 0, seeks_back = 0, seeks_forward = 0;
};

ReplayPlayerResult playReplay(const std::string& path, const ReplayPlayerOptions& opts);

}  // namespace microsim
