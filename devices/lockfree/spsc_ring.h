#pragma once
// A bounded single-producer single-consumer ring (the rigtorp/SPSCQueue shape):
// capacity fixed at construction, no copy or move, each index on its own cache line,
// memory orders written out. tryPush/tryPop are wait-free, noexcept and never
// allocate: the producer may be the 1 kHz haptic thread. With kCheckThreads (on in
// debug builds) each side remembers the first thread that used it and aborts with a
// message when another thread does (moodycamel's re-entrancy guard): one relaxed
// compare-exchange per call.
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <thread>
#include <type_traits>

namespace microsim {

inline constexpr size_t kCacheLine = 64;
#ifdef NDEBUG
inline constexpr bool kSpscCheckThreadsByDefault = false;
#else
inline constexpr bool kSpscCheckThreadsByDefault = true;
#endif

template <typename T, bool kCheckThreads = kSpscCheckThreadsByDefault>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "ring slots are copied with plain stores");

 public:
  // Allocates capacity + 1 slots (one stays empty to tell full from empty).
  explicit SpscRing(size_t capacity) : slots_(capacity + 1), buf_(new T[capacity + 1]) {}
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer thread. False when full (nothing written).
  [[nodiscard]] bool tryPush(const T& v) noexcept {
    checkThread(producer_, "producer");
    const size_t w = write_.load(std::memory_order_relaxed);
    size_t next = w + 1;
    if (next == slots_) next = 0;
    if (next == read_cache_) {
      read_cache_ = read_.load(std::memory_order_acquire);
      if (next == read_cache_) return false;
    }
    buf_[w] = v;
    write_.store(next, std::memory_order_release);
    return true;
  }

  // Consumer thread. False when empty.
  [[nodiscard]] bool tryPop(T& out) noexcept {
    checkThread(consumer_, "consumer");
    const size_t r = read_.load(std::memory_order_relaxed);
    if (r == write_cache_) {
      write_cache_ = write_.load(std::memory_order_acquire);
      if (r == write_cache_) return false;
    }
    out = buf_[r];
    size_t next = r + 1;
    if (next == slots_) next = 0;
    read_.store(next, std::memory_order_release);
    return true;
  }

  // Free slots as the producer sees them (a lower bound). Producer thread.
  size_t freeSlots() const noexcept {
    const size_t w = write_.load(std::memory_order_relaxed);
    const size_t r = read_.load(std::memory_order_acquire);
    const size_t used = w >= r ? w - r : slots_ - r + w;
    return slots_ - 1 - used;
  }
  size_t capacity() const noexcept { return slots_ - 1; }

 private:
  using Owner = std::atomic<std::thread::id>;
  static void checkThread(Owner& o, const char* side) noexcept {
    if constexpr (kCheckThreads) {
      std::thread::id none{};
      const std::thread::id me = std::this_thread::get_id();
      if (!o.compare_exchange_strong(none, me, std::memory_order_relaxed) && none != me) {
        std::fprintf(stderr, "SPSC ring: a second thread used the %s side\n", side);
        std::abort();
      }
    }
  }
  Owner producer_{}, consumer_{};
  const size_t slots_;
  std::unique_ptr<T[]> buf_;
  alignas(kCacheLine) std::atomic<size_t> write_{0};
  alignas(kCacheLine) size_t read_cache_ = 0;  // producer's copy of read_
  alignas(kCacheLine) std::atomic<size_t> read_{0};
  alignas(kCacheLine) size_t write_cache_ = 0;  // consumer's copy of write_
};

}  // namespace microsim
