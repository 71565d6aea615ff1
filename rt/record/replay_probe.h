#pragma once
// A recording as a probe (--device replay:FILE): each read() returns the next tick's
// report exactly as the recorded session read it (its status, position, velocity,
// orientation, buttons), so a timing test can drive the simulator with a real
// trainee's motion. Forces written are kept, not sent anywhere. The capabilities are
// the recorded device's. open() reads the file (setup: allocates, throws InputError);
// read()/write() are the haptic thread's: noexcept, no allocation, no blocking.
#include <atomic>
#include <string>
#include <vector>

#include "devices/probe.h"
#include "rt/session_tick.h"

namespace microsim {

class ReplayProbe final : public Probe {
 public:
  explicit ReplayProbe(std::string path, bool loop = false);
  void open() override;
  const ProbeCapabilities& capabilities() const noexcept override { return caps_; }
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override;
  IoStatus write(const ProbeCommand& cmd) noexcept override;
  void setSafe() noexcept override;
  // Every recorded tick has been played (never, when looping). Any thread.
  bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }
  double durationSeconds() const noexcept;

 private:
  std::string path_;
  bool loop_;
  ProbeCapabilities caps_;
  std::vector<SessionTick> ticks_;
  size_t next_ = 0;
  uint64_t sequence_ = 0;
  glm::dvec3 last_force_{0.0};
  std::atomic<bool> finished_{false};
};

// A recording's tick as the report it was read from.
ProbeState readingOf(const SessionTick& t) noexcept;

}  // namespace microsim
