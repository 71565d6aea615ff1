#pragma once
// What the instruments sound like this tick: the haptic thread publishes it each tick
// (HapticSinks::sound) through a wait-free LatestValue, and the audio thread
// (rt/audio/sound_thread.h) synthesises from the newest one. Plain data.
#include <cstdint>

namespace microsim {

struct SoundParams {
  int64_t time_ns = 0;         // the tick's session time (since the session began) [ns]
  int64_t wall_ns = 0;         // the tick's monotonicNs(): for measuring latency
  double drill_speed = 0.0;    // the burr's speed, 0..1 of its running speed
  double drill_rot_hz = 0.0;   // its rotation frequency at no load [Hz]
  double drill_load = 0.0;     // the burr's pressure on the tissue, 0..1 of its stall force
  double cut_hardness = 0.0;   // what it is cutting: 0 the softest tissue .. 1 bone (log of Archard's H)
  bool cutting = false;        // the switch on and the tip in tissue
  bool aspirator_on = false;   // the aspirator's suction running (its switch held)
  double occlusion = 0.0;      // its mouth covered by tissue, 0..1
  double fluid = 0.0;          // its mouth in blood or rinse, 0..1 (the operating field's, scene/fluid/)
  bool over_limit = false;     // in contact above the tissue's force limit
};

}  // namespace microsim
