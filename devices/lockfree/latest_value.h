#pragma once
// The newest value from one writer to one reader, wait-free on both sides: a triple
// buffer. The writer never waits for the reader and vice versa; the reader always gets
// a complete value (never torn), possibly the same one again. No allocation after
// construction. Used for the latest tool pose and force (haptic -> render).
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace microsim {

template <typename T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  LatestValue() = default;
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  // Writer thread.
  void publish(const T& v) noexcept {
    buf_[back_] = v;
    // Swap our back buffer with the middle one and flag it fresh.
    const uint32_t prev = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    back_ = prev & kIndex;
  }

  // Reader thread. Returns true when the value is newer than the last read.
  bool read(T& out) noexcept {
    bool fresh = false;
    if (middle_.load(std::memory_order_relaxed) & kFresh) {
      const uint32_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = prev & kIndex;
      fresh = true;
    }
    out = buf_[front_];
    return fresh;
  }

 private:
  static constexpr uint32_t kFresh = 4, kIndex = 3;
  T buf_[3]{};
  alignas(64) std::atomic<uint32_t> middle_{1};
  alignas(64) uint32_t back_ = 0;   // writer's
  alignas(64) uint32_t front_ = 2;  // reader's
};

}  // namespace microsim
