#include "rt/periodic.h"

#include <cerrno>

namespace microsim {

void MonotonicClockSource::sleepUntil(int64_t t_ns) noexcept {
  const timespec ts{time_t(t_ns / 1000000000LL), long(t_ns % 1000000000LL)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

MonotonicClockSource& MonotonicClockSource::instance() noexcept {
  static MonotonicClockSource s;
  return s;
}

PeriodicClock::Tick PeriodicClock::waitNext() noexcept {
  Tick t{};
  int64_t now = source_.now();
  uint32_t skipped = 0;
  // Late: skip the deadlines already past, counting them.
  while (next_ <= now - period_) {
    next_ += period_;
    ++skipped;
  }
  overruns_ += skipped;
  const int64_t sleep_until = next_ - spin_;
  if (sleep_until > now) {
    source_.sleepUntil(sleep_until);
    now = source_.now();
    t.sleep_late_ns = now > next_ ? now - next_ : 0;
  }
  for (int64_t prev = now; now < next_; prev = now) {
    now = source_.now();
    if (now - prev > t.max_spin_gap_ns) t.max_spin_gap_ns = now - prev;
  }
  t.deadline_ns = next_;
  t.woke_ns = now;
  t.dt_ns = last_woke_ ? now - last_woke_ : period_;
  t.skipped = skipped;
  last_woke_ = now;
  next_ += period_;
  return t;
}

}  // namespace microsim
