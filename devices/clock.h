#pragma once
// The one monotonic clock of the program: CLOCK_MONOTONIC [ns]. It times the haptic
// ticks (the probes' now_ns), the device threads' packets and cut records. Any thread;
// no system call beyond clock_gettime (vDSO), never blocks or allocates.
#include <cstdint>
#include <ctime>

namespace microsim {

inline int64_t monotonicNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

}  // namespace microsim
