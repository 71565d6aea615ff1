#pragma once
// The black-box recorder: the last N haptic ticks in a ring allocated at start.
// The haptic thread records every tick (noexcept, no allocation, no lock). A dump
// freezes the ring: at the start of each device fault (the haptic thread itself), or on
// request (a key, SIGUSR1: any thread, and async-signal-safe). The haptic thread stops
// recording at its next tick; the simulator's main thread copies the frozen ring,
// writes it out as CSV (BlackBoxDumper, rt/sim) and thaws it, re-arming it for the
// next fault or request. The haptic thread never waits for the dump; the ticks made
// while it is frozen (one render frame, about 33) are not recorded.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace microsim {

// Why the ring froze.
enum class FreezeReason : uint8_t { kNone = 0, kDeviceFault = 1, kRequest = 2 };

struct TickRecord {
  uint64_t tick = 0;
  int64_t time_ns = 0;          // CLOCK_MONOTONIC at wake-up
  int32_t period_error_ns = 0;  // woke minus deadline
  int32_t work_ns = 0;          // time spent in the tick
  float device_scene_mm[3] = {};  // the device mapped into the scene
  float tool_scene_mm[3] = {};    // the tool drawn (proxy)
  float force_scene_n[3] = {};    // force commanded (after clamping)
  uint32_t buttons = 0;
  uint8_t io_status = 0;        // IoStatus of the read
  uint8_t safe = 0;             // 1: the probe was in its safe state
  uint8_t cutting = 0;
  uint8_t pad = 0;
};

// The tick as the black box keeps it, from its outcome (haptic thread; noexcept).
struct TickOutcome;
TickRecord blackBoxRecordOf(const TickOutcome& t) noexcept;

class BlackBox {
 public:
  explicit BlackBox(size_t capacity);  // allocates
  BlackBox(const BlackBox&) = delete;
  BlackBox& operator=(const BlackBox&) = delete;

  // Haptic thread. A ring already frozen stays frozen with its first reason.
  void record(const TickRecord& r) noexcept;
  void freezeFromHaptic(FreezeReason why) noexcept {
    if (frozen_.load(std::memory_order_relaxed)) return;
    reason_.store(why, std::memory_order_relaxed);
    frozen_.store(true, std::memory_order_release);
  }
  // Haptic thread, once per tick: honours a pending request by freezing.
  void pollRequest() noexcept {
    if (requested_.exchange(false, std::memory_order_acq_rel)) freezeFromHaptic(FreezeReason::kRequest);
  }

  // Any other thread; requestDump() is also async-signal-safe (one lock-free store).
  void requestDump() noexcept { requested_.store(true, std::memory_order_release); }
  bool frozen() const noexcept { return frozen_.load(std::memory_order_acquire); }
  // Why it froze; meaningful while frozen().
  FreezeReason reason() const noexcept { return reason_.load(std::memory_order_relaxed); }
  size_t capacity() const noexcept { return ring_.size(); }
  // Copies the frozen ring (oldest first) and thaws it. Returns false when the ring
  // is not frozen. Allocates.
  bool takeSnapshot(std::vector<TickRecord>& out);
  // Writes records as CSV; throws std::runtime_error on I/O failure.
  static void writeCsv(const std::string& path, const std::vector<TickRecord>& records);

 private:
  std::vector<TickRecord> ring_;
  uint64_t written_ = 0;  // haptic thread's count; read by the dumper only while frozen
  std::atomic<bool> frozen_{false};
  std::atomic<bool> requested_{false};
  std::atomic<FreezeReason> reason_{FreezeReason::kNone};
  static_assert(std::atomic<bool>::is_always_lock_free, "requestDump() runs in a signal handler");
};

}  // namespace microsim
