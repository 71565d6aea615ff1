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

void ThreadedProbe::describe(std::string name, const glm::dvec3& workspace_min_mm, const glm::dvec3& workspace_max_mm,
                             double max_force_n, double max_stiffness_n_per_mm) {
  caps_.name = std::move(name);
  caps_.workspace_min_mm = workspace_min_mm;
  caps_.workspace_max_mm = workspace_max_mm;
  caps_.max_force_n = max_force_n;
  caps_.max_stiffness_n_per_mm = max_stiffness_n_per_mm;
}

void ThreadedProbe::startDeviceThread(std::function<void()> body) {
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this, body = std::move(body)] {
    fifo_.store(raiseDeviceThread(priority_), std::memory_order_relaxed);
    body();
  });
}

void ThreadedProbe::stopDeviceThread() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

}  // namespace microsim
