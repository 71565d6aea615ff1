#include "rt/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include "scene/error.h"

namespace microsim {
namespace {

// "" when granted, else why not.
std::string lockMemory() {
  return mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? std::string() : std::string(std::strerror(errno));
}

std::string setFifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  return e == 0 ? std::string() : std::string(std::strerror(e));
}

constexpr const char* kHowToGrant = "run as root, or grant CAP_SYS_NICE (or an RLIMIT_RTPRIO) and CAP_IPC_LOCK (or an RLIMIT_MEMLOCK)";

}  // namespace

RealtimeReport applyRealtime(const RealtimeSettings& s) noexcept {
  RealtimeReport r;
  try {
    std::string refused;
    if (s.enable && s.lock_memory) {
      const std::string why = lockMemory();
      r.locked = why.empty();
      if (!r.locked) refused += "mlockall: " + why + "; ";
    }
    if (s.enable) {
      const std::string why = setFifo(s.priority);
      r.fifo = why.empty();
      if (!r.fifo) refused += "SCHED_FIFO: " + why + "; ";
    }
    if (s.cpu >= 0) {  // affinity is not a privilege: it applies with enable off too
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(s.cpu, &set);
      const int a = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
      r.pinned = a == 0;
      if (!r.pinned) refused += "affinity to CPU " + std::to_string(s.cpu) + ": " + std::strerror(a) + "; ";
    }
    if (!refused.empty())
      r.warning = "real-time settings not granted (" + refused + "timing will suffer; " + kHowToGrant + ")";
  } catch (...) {
    r.warning = "real-time settings: out of memory while reporting";  // setup time; the thread still runs
  }
  return r;
}

void prefaultStack() noexcept {
  constexpr size_t kBytes = 256 * 1024;
  unsigned char page[kBytes];
  for (size_t i = 0; i < kBytes; i += 4096) page[i] = 0;
  asm volatile("" : : "r"(page) : "memory");  // the stores happen: the compiler may not drop them
}

void requireRealtime(const RealtimeSettings& s) {
  if (!s.enable || !s.enforce) return;
  int policy = 0;
  sched_param was{};
  pthread_getschedparam(pthread_self(), &policy, &was);
  const std::string fifo = setFifo(s.priority);
  if (fifo.empty()) pthread_setschedparam(pthread_self(), policy, &was);  // back to what it was: always permitted
  const std::string lock = s.lock_memory ? lockMemory() : std::string();
  if (fifo.empty() && lock.empty()) return;
  std::string what;
  if (!fifo.empty()) what = "SCHED_FIFO at priority " + std::to_string(s.priority) + " (" + fifo + ")";
  if (!lock.empty()) what += (what.empty() ? "" : " and ") + std::string("mlockall (") + lock + ")";
  throw InputError("--realtime enforce", "refused: " + what + "; " + kHowToGrant + ", or use --realtime on to run with a warning");
}

}  // namespace microsim
