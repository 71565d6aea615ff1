#include "rt/thread_usage.h"

#include <sys/resource.h>

namespace microsim {

ThreadUsage threadUsage() noexcept {
  rusage r{};
  ThreadUsage u;
  if (getrusage(RUSAGE_THREAD, &r) != 0) return u;
  u.minor_faults = r.ru_minflt;
  u.major_faults = r.ru_majflt;
  u.voluntary_switches = r.ru_nvcsw;
  u.involuntary_switches = r.ru_nivcsw;
  return u;
}

ThreadUsage operator-(const ThreadUsage& a, const ThreadUsage& b) noexcept {
  return {a.minor_faults - b.minor_faults, a.major_faults - b.major_faults,
          a.voluntary_switches - b.voluntary_switches, a.involuntary_switches - b.involuntary_switches};
}

}  // namespace microsim
