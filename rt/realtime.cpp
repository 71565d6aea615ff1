#include "rt/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace microsim {

RealtimeReport applyRealtime(const RealtimeSettings& s) {
  RealtimeReport r;
  if (!s.enable) return r;
  std::string refused;
  if (s.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) r.locked = true;
    else refused += std::string("mlockall: ") + std::strerror(errno) + "; ";
  }
  sched_param p{};
  p.sched_priority = s.priority;
  const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (e == 0) r.fifo = true;
  else refused += std::string("SCHED_FIFO: ") + std::strerror(e) + "; ";
  if (s.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(s.cpu, &set);
    const int a = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (a == 0) r.pinned = true;
    else refused += "affinity to CPU " + std::to_string(s.cpu) + ": " + std::strerror(a) + "; ";
  }
  if (!refused.empty()) {
    r.warning = "real-time settings not granted (" + refused + "timing will suffer; run as root or grant CAP_SYS_NICE and RLIMIT_MEMLOCK)";
    if (s.enforce) throw std::runtime_error(r.warning);
  }
  return r;
}

}  // namespace microsim
