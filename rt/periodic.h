#pragma once
// A fixed-period loop clock on absolute deadlines: clock_nanosleep(TIMER_ABSTIME) on
// CLOCK_MONOTONIC, optionally spinning the last microseconds. A late tick skips ahead
// to the next future deadline and counts the missed ones instead of bursting to catch
// up. waitNext() blocks only in the kernel's sleep; it never allocates.
#include <cstdint>

#include "devices/clock.h"

namespace microsim {

// Where a PeriodicClock reads the time and sleeps: the monotonic clock and
// clock_nanosleep, or a test's own time.
class ClockSource {
 public:
  virtual ~ClockSource() = default;
  virtual int64_t now() noexcept = 0;
  // Blocks until now() >= t_ns (it may wake later, never earlier).
  virtual void sleepUntil(int64_t t_ns) noexcept = 0;
};

// CLOCK_MONOTONIC and clock_nanosleep(TIMER_ABSTIME), retried across signals.
class MonotonicClockSource final : public ClockSource {
 public:
  int64_t now() noexcept override { return monotonicNs(); }
  void sleepUntil(int64_t t_ns) noexcept override;
  static MonotonicClockSource& instance() noexcept;
};

// Late ticks by where they lost their time (see PeriodicClock::Tick). Counted by the
// loop's own thread; no allocation.
struct LateTicks {
  static constexpr int64_t kLateNs = 250000;  // later than this counts
  uint64_t in_sleep = 0;  // the sleep itself returned after the deadline
  uint64_t in_spin = 0;   // the thread woke in time and lost its CPU while spinning
  uint64_t other = 0;     // neither (a deadline already past when the wait began)
  int64_t max_spin_gap_ns = 0;
  void count(int64_t deadline_ns, int64_t woke_ns, int64_t sleep_late_ns, int64_t spin_gap_ns) noexcept {
    if (spin_gap_ns > max_spin_gap_ns) max_spin_gap_ns = spin_gap_ns;
    const int64_t late = woke_ns - deadline_ns;
    if (late <= kLateNs) return;
    if (2 * sleep_late_ns >= late) ++in_sleep;
    else if (2 * spin_gap_ns >= late) ++in_spin;
    else ++other;
  }
};

class PeriodicClock {
 public:
  // period_ns > 0; spin_ns: the final part of each wait spent spinning (0: pure sleep).
  // `source` must outlive the clock.
  PeriodicClock(int64_t period_ns, int64_t spin_ns = 0, ClockSource& source = MonotonicClockSource::instance()) noexcept
      : period_(period_ns), spin_(spin_ns), source_(source) {}
  void start(int64_t now_ns) noexcept { next_ = now_ns + period_; }

  struct Tick {
    int64_t deadline_ns;  // when this tick was due
    int64_t woke_ns;      // when it actually started
    int64_t dt_ns;        // since the previous tick started
    uint32_t skipped;     // deadlines missed before this one
    // Where a late tick lost its time. The sleep returned this long after the deadline
    // (0 when it returned in time: a timer or scheduling delay otherwise); while
    // spinning, two successive clock reads were at most this far apart (a running
    // thread that lost its CPU: an interrupt, a preemption, or the hypervisor).
    int64_t sleep_late_ns;
    int64_t max_spin_gap_ns;
  };
  // Sleeps until the next deadline and returns its timing.
  Tick waitNext() noexcept;
  uint64_t overruns() const noexcept { return overruns_; }
  int64_t period() const noexcept { return period_; }

 private:
  int64_t period_, spin_;
  ClockSource& source_;
  int64_t next_ = 0, last_woke_ = 0;
  uint64_t overruns_ = 0;
};

}  // namespace microsim
