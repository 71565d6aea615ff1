#pragma once
// The 1 kHz haptic thread: probe I/O, proxy contact and force, cutting that edits the
// haptic thread's own LLO, and publication to the scene buffer. After start() its
// loop never blocks (except in the period sleep), never allocates, never takes a lock
// and bounds every call it makes. A device fault puts the probe in its safe state
// (zero force) in the same tick, and is counted and published; the loop keeps going
// and leaves the safe state when the device reports again (force ramps back in).
#include <array>
#include <atomic>
#include <functional>
#include <thread>

#include "devices/probe.h"
#include "rt/blackbox.h"
#include "rt/histogram.h"
#include "rt/periodic.h"
#include "rt/realtime.h"
#include "rt/thread_usage.h"
#include "rt/scene_buffer.h"
#include "scene/contact.h"
#include "scene/cutting.h"

namespace microsim {

struct HapticConfig {
  int64_t period_ns = 1000000;     // 1 kHz
  int64_t spin_ns = 0;             // spin the last part of each wait
  RealtimeSettings realtime;
  double tool_radius_mm = 2.0;
  size_t blackbox_ticks = 10000;   // the black box keeps the last 10 s
  int no_data_timeout_ticks = 50;  // this many ticks without a report is a timeout fault
  int force_ramp_ticks = 100;      // after a fault clears, force returns over this many ticks
  glm::dvec3 device_offset_mm{0.0};  // scene = device * scale + offset (+ what the clutch moved)
  double device_scale = 1.0;
};

struct HapticStats {
  Histogram period_error_us{20000}, work_us{20000}, io_us{20000};
  uint64_t ticks = 0, overruns = 0;
  uint64_t edits_made = 0, cuts_paused_ring_full = 0;
  std::array<uint64_t, kIoStatusCount> fault_ticks{};     // per IoStatus: ticks spent in that fault
  std::array<uint64_t, kIoStatusCount> fault_episodes{};  // per IoStatus: times entered
  uint64_t allocations_after_start = 0;
  bool pool_full = false;
  RealtimeReport realtime;
  ThreadUsage usage;  // the haptic thread's faults and context switches over its loop
  LateTicks late;     // its late ticks by cause
  RemovalCounts removed;
};

class HapticLoop {
 public:
  HapticLoop(Probe& probe, Llo& llo, const TissueTable& tissues, SceneBuffer& buffer, HapticConfig cfg);
  ~HapticLoop();
  HapticLoop(const HapticLoop&) = delete;
  HapticLoop& operator=(const HapticLoop&) = delete;

  // Starts the thread (setup: may allocate). stop() joins it.
  void start();
  void stop();
  bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  // One tick at time now_ns, dt_ns after the previous one, period_error_ns after its
  // deadline (the thread calls this; tests may call it directly).
  void tick(int64_t now_ns, int64_t dt_ns, int64_t period_error_ns = 0) noexcept;

  // Safe to read after stop(), or from the haptic thread itself.
  const HapticStats& stats() const noexcept { return stats_; }
  BlackBox& blackbox() noexcept { return blackbox_; }
  // Live counters, any thread.
  uint64_t ticksLive() const noexcept { return ticks_live_.load(std::memory_order_relaxed); }
  // The period error's q-quantile so far [µs], read while the loop runs (the
  // histogram is single-writer atomic); reads 40,000 counters, so call it rarely.
  double periodErrorQuantileLive(double q) const noexcept { return stats_.period_error_us.quantile(q); }
  void setCutEnabled(bool on) noexcept { cut_enabled_.store(on, std::memory_order_relaxed); }

 private:
  void run();
  // The steps of a tick, in order (haptic thread; noexcept, no allocation).
  IoStatus readProbe(int64_t now_ns) noexcept;  // reads, maps to the scene, applies the clutch
  bool updateSafety(IoStatus st) noexcept;      // safe state on a fault; true when one began
  void cut(const ContactResult& c, int64_t now_ns, int64_t dt_ns) noexcept;
  ToolState publishTool(const ContactResult& c, const glm::dvec3& force_n, int64_t now_ns) noexcept;
  Probe& probe_;
  Llo& llo_;
  const TissueTable& tissues_;
  SceneBuffer& buffer_;
  HapticConfig cfg_;
  ProxyContact contact_;
  BlackBox blackbox_;
  HapticStats stats_;
  ProbeState state_;
  bool have_state_ = false, safe_ = true, in_fault_ = false;
  // Clutch: held since the last tick; the tool's place when it closed; what it has
  // moved the device-to-scene mapping by; the last contact's proxy (the tool drawn).
  bool clutched_ = false;
  glm::dvec3 clutch_anchor_mm_{0.0}, clutch_offset_mm_{0.0}, last_proxy_mm_{0.0};
  int no_data_ticks_ = 0, since_recovery_ = 0;
  uint32_t cut_sequence_ = 0;
  uint8_t last_fault_ = 0;
  std::atomic<bool> running_{false}, stop_{false}, cut_enabled_{true};
  std::atomic<uint64_t> ticks_live_{0};
  std::thread thread_;
};

// What the bare loop's thread was granted, and what the kernel counted against it.
struct BareLoopInfo {
  RealtimeReport realtime;
  ThreadUsage usage;
  LateTicks late;
};

// The machine's own baseline: the same clock and scheduler settings, no work.
// Runs on a new thread for `seconds` and returns its period-error histogram [µs].
// The calling thread waits, calling on_progress(seconds so far) about ten times a
// second when it is given.
Histogram runBareLoop(double seconds, int64_t period_ns, int64_t spin_ns, const RealtimeSettings& rt,
                      BareLoopInfo* info = nullptr, const std::function<void(double)>& on_progress = {});

}  // namespace microsim
