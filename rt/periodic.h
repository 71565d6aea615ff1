#pragma once
// A fixed-period loop clock on absolute deadlines: clock_nanosleep(TIMER_ABSTIME) on
// CLOCK_MONOTONIC, optionally spinning the last microseconds. A late tick skips ahead
// to the next future deadline and counts the missed ones instead of bursting to catch
// up. waitNext() blocks only in the kernel's sleep; it never allocates.
#include <cstdint>

#include "devices/clock.h"

namespace microsim {

class PeriodicClock {
 public:
  // period_ns > 0; spin_ns: the final part of each wait spent spinning (0: pure sleep).
  PeriodicClock(int64_t period_ns, int64_t spin_ns = 0) noexcept : period_(period_ns), spin_(spin_ns) {}
  void start(int64_t now_ns) noexcept { next_ = now_ns + period_; }

  struct Tick {
    int64_t deadline_ns;  // when this tick was due
    int64_t woke_ns;      // when it actually started
    int64_t dt_ns;        // since the previous tick started
    uint32_t skipped;     // deadlines missed before this one
  };
  // Sleeps until the next deadline and returns its timing.
  Tick waitNext() noexcept;
  uint64_t overruns() const noexcept { return overruns_; }
  int64_t period() const noexcept { return period_; }

 private:
  int64_t period_, spin_;
  int64_t next_ = 0, last_woke_ = 0;
  uint64_t overruns_ = 0;
};

}  // namespace microsim
