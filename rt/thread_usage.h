#pragma once
// What the kernel counted against the calling thread (getrusage(RUSAGE_THREAD)): page
// faults and context switches. One system call: read it around a loop, not in a tick.
#include <cstdint>

namespace microsim {

struct ThreadUsage {
  int64_t minor_faults = 0, major_faults = 0;
  int64_t voluntary_switches = 0;    // the thread slept (the period wait)
  int64_t involuntary_switches = 0;  // the kernel took the CPU away: preemption
};

ThreadUsage threadUsage() noexcept;  // calling thread; zeros if the kernel refuses
ThreadUsage operator-(const ThreadUsage& a, const ThreadUsage& b) noexcept;

}  // namespace microsim
