#pragma once
// The instruments' sound played live through OpenAL Soft (its null backend: a device
// that plays into nothing at the real rate), fed as the 1 kHz haptic thread feeds it:
// what the sound test and the latency benchmark share. Test code: allocates, sleeps.
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include "devices/clock.h"
#include "rt/audio/sound_thread.h"

namespace microsim::test {

class LiveSound {
 public:
  // force_null: the null backend whatever ALSOFT_DRIVERS says (tests); else only where
  // it says nothing (a benchmark may be pointed at a real device).
  explicit LiveSound(bool force_null) : sound_(settings(force_null), params_, vessel_) {}

  // One tick a millisecond for `ms` ms, each publishing params_at(tick) stamped with its
  // session and wall time; then stops the thread and gives its report.
  template <typename ParamsAt>
  SoundReport play(int ms, ParamsAt&& params_at) {
    sound_.start();
    for (int k = 0; k < ms; ++k) {
      SoundParams p = params_at(k);
      p.time_ns = int64_t(k) * 1000000;
      p.wall_ns = monotonicNs();
      params_.publish(p);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    sound_.stop();
    return sound_.report();
  }

 private:
  static SoundSettings settings(bool force_null) {
    ::setenv("ALSOFT_DRIVERS", "null", force_null ? 1 : 0);
    SoundSettings s;
    s.live = true;
    s.alsoft_conf = std::string(MICROSIM_SOURCE_DIR) + "/config/alsoft.conf";
    return s;
  }
  LatestValue<SoundParams> params_;
  LatestValue<double> vessel_;
  SoundThread sound_;
};

}  // namespace microsim::test
