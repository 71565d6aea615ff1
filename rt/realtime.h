#pragma once
// Real-time scheduling for a thread: SCHED_FIFO, mlockall and CPU affinity when the
// system permits. Setup time (call from the thread being configured, before its loop).
#include <string>

namespace microsim {

struct RealtimeSettings {
  bool enable = true;      // try SCHED_FIFO + mlockall
  bool enforce = false;    // fail (throw) instead of warning when not permitted
  int priority = 80;       // SCHED_FIFO priority 1..99
  int cpu = -1;            // pin to this CPU, -1: no pinning
  bool lock_memory = true; // mlockall(MCL_CURRENT | MCL_FUTURE)
};

struct RealtimeReport {
  bool fifo = false, locked = false, pinned = false;
  std::string warning;  // empty when everything asked for was granted
};

// Applies `s` to the calling thread. Throws std::runtime_error when s.enforce and
// something was refused; otherwise reports what was granted.
RealtimeReport applyRealtime(const RealtimeSettings& s);

}  // namespace microsim
