#include "devices/device_thread.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>

namespace microsim {

bool raiseDeviceThread(int fifo_priority) noexcept {
  if (fifo_priority <= 0) return false;
  sched_param p{};
  p.sched_priority = std::clamp(fifo_priority, sched_get_priority_min(SCHED_FIFO), sched_get_priority_max(SCHED_FIFO));
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

}  // namespace microsim
