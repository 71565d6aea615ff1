#pragma once
// A backend's own device thread (USB transfers, hidraw reads) runs beside the haptic
// thread and feeds it: when the haptic thread runs SCHED_FIFO, a device thread left at
// the default scheduling waits behind every other process on a loaded machine, and the
// probe times out though the device is fine. ThreadedProbe is the probe with such a
// thread: it raises the thread to the priority the session asked for as it starts.
#include <atomic>
#include <functional>
#include <string>
#include <thread>

#include "devices/probe.h"

namespace microsim {

// Raises the calling thread to SCHED_FIFO at fifo_priority (1..99); 0 or less leaves it
// as it is. Returns whether the thread now runs at that priority (false where the
// system refuses it: no CAP_SYS_NICE, no RLIMIT_RTPRIO). Never throws, never blocks.
bool raiseDeviceThread(int fifo_priority) noexcept;

// A probe whose backend reads its device on a thread of its own.
class ThreadedProbe : public Probe {
 public:
  const ProbeCapabilities& capabilities() const noexcept override { return caps_; }
  void setDeviceThreadPriority(int p) noexcept override { priority_ = p; }
  bool deviceThreadRealtime() const noexcept override { return fifo_.load(std::memory_order_relaxed); }

 protected:
  // Setup (open()): starts body on the device thread, raised first. body returns once
  // stopping() is true.
  void startDeviceThread(std::function<void()> body);
  // Tells the thread to stop and joins it (the backend's destructor, before it closes
  // its device). Main thread; blocks until the thread's body returns.
  void stopDeviceThread();
  bool stopping() const noexcept { return stop_.load(std::memory_order_acquire); }

  // Setup (the constructor): what the device is and can do.
  void describe(std::string name, const glm::dvec3& workspace_min_mm, const glm::dvec3& workspace_max_mm,
                double max_force_n, double max_stiffness_n_per_mm);

  ProbeCapabilities caps_;

 private:
  std::thread thread_;
  std::atomic<bool> stop_{false};
  int priority_ = 0;              // SCHED_FIFO for the thread, 0: the default scheduling
  std::atomic<bool> fifo_{false};  // the thread runs at it
};

}  // namespace microsim
