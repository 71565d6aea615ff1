#include "rt/periodic.h"

#include <cerrno>

namespace microsim {

PeriodicClock::Tick PeriodicClock::waitNext() noexcept {
  Tick t{};
  int64_t now = monotonicNs();
  uint32_t skipped = 0;
  // Late: skip the deadlines already past, counting them.
  while (next_ <= now - period_) {
    next_ += period_;
    ++skipped;
  }
  overruns_ += skipped;
  const int64_t sleep_until = next_ - spin_;
  if (sleep_until > now) {
    timespec ts{time_t(sleep_until / 1000000000LL), long(sleep_until % 1000000000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  while ((now = monotonicNs()) < next_) {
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
