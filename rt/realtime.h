#pragma once
// Real-time scheduling for a thread: SCHED_FIFO, mlockall and CPU affinity when the
// system permits. Setup time.
#include <string>

namespace microsim {

struct RealtimeSettings {
  bool enable = true;      // try SCHED_FIFO + mlockall (cpu applies either way)
  bool enforce = false;    // refuse to start (requireRealtime) instead of warning
  int priority = 80;       // SCHED_FIFO priority 1..99
  int cpu = -1;            // pin to this CPU, -1: no pinning
  bool lock_memory = true; // mlockall(MCL_CURRENT | MCL_FUTURE)
};

struct RealtimeReport {
  bool fifo = false, locked = false, pinned = false;
  std::string warning;  // empty when everything asked for was granted
};

// Applies `s` to the calling thread (call it from the thread being configured, before
// its loop) and reports what was granted. Never throws: a thread cannot refuse to run
// once started, so `enforce` is checked before any thread starts, by requireRealtime.
RealtimeReport applyRealtime(const RealtimeSettings& s) noexcept;

// When s.enable and s.enforce: checks on the calling thread, before any other thread
// starts, that SCHED_FIFO at s.priority and mlockall are both permitted, and throws
// InputError("--realtime enforce", ...) naming what was refused (SCHED_FIFO, mlockall or
// both) and why. The check leaves the memory locked (as the haptic thread would) and
// the calling thread's scheduling as it was. Does nothing otherwise.
void requireRealtime(const RealtimeSettings& s);

// Touches the next 256 KiB of the calling thread's stack, so that the loop that
// follows takes no page fault for it, whether or not mlockall was granted.
void prefaultStack() noexcept;

}  // namespace microsim
