#pragma once
// The haptic thread's view of a streaming device's health, shared by the USB
// backends: from the device thread's latest snapshot (connected, how many packets
// passed and failed their checks, when the newest valid one arrived) it gives the
// tick's fault status, or kOk when the stream is healthy and the caller may decode.
// Haptic thread; noexcept, no allocation.
#include <cstdint>

#include "devices/probe.h"

namespace microsim {

class StreamWatch {
 public:
  explicit StreamWatch(double timeout_ms) noexcept : timeout_ns_(int64_t(timeout_ms * 1e6)) {}
  // kDisconnected, kMalformed (a packet failed since the last tick), kNoData (none
  // yet, within ten timeouts of the first tick), kTimeout (no valid packet for the
  // timeout), or kOk.
  [[nodiscard]] IoStatus check(bool connected, uint64_t valid, uint64_t rejected, int64_t received_ns,
                               int64_t now_ns) noexcept {
    if (!connected) return IoStatus::kDisconnected;
    if (first_ns_ == 0) first_ns_ = now_ns;
    const bool bad = rejected != seen_rejected_;
    seen_rejected_ = rejected;
    if (bad) return IoStatus::kMalformed;
    if (valid == 0) return now_ns - first_ns_ > 10 * timeout_ns_ ? IoStatus::kTimeout : IoStatus::kNoData;
    if (now_ns - received_ns > timeout_ns_) return IoStatus::kTimeout;
    return IoStatus::kOk;
  }
  // True once per new valid packet.
  [[nodiscard]] bool fresh(uint64_t valid) noexcept {
    const bool f = valid != seen_valid_;
    seen_valid_ = valid;
    return f;
  }

 private:
  int64_t timeout_ns_;
  int64_t first_ns_ = 0;
  uint64_t seen_rejected_ = 0, seen_valid_ = 0;
};

}  // namespace microsim
