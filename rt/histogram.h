#pragma once
// A fixed histogram of durations in microseconds: 1 µs bins up to `max_us`, one
// overflow bin, and the exact maximum. Bins are allocated at construction; add() is
// noexcept and allocation-free (haptic thread).
//
// One writer, any number of readers at once: every field is an atomic that only the
// writer stores (a relaxed load and store, no read-modify-write, so add() costs what
// plain increments cost on x86). A reader on another thread, for example the progress
// line, sees a slightly stale but consistent-enough histogram; after the writer has
// stopped (and been joined) it sees the exact one. Copies read the source the same way.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace microsim {

class Histogram {
 public:
  explicit Histogram(uint32_t max_us = 20000);
  Histogram(const Histogram& o);
  Histogram& operator=(const Histogram& o);

  // Writer only.
  void add(double us) noexcept {
    if (!(us >= 0.0)) us = 0.0;
    const size_t b = us >= double(max_us_) + 1.0 ? size_t(max_us_) + 1 : size_t(us);
    bump(bins_[b], 1);
    bump(count_, 1);
    if (us > max_.load(std::memory_order_relaxed)) max_.store(us, std::memory_order_relaxed);
    sum_.store(sum_.load(std::memory_order_relaxed) + us, std::memory_order_relaxed);
  }
  void clear() noexcept;

  // Any thread.
  uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }
  double max() const noexcept { return max_.load(std::memory_order_relaxed); }
  double mean() const noexcept { return count() ? sum_.load(std::memory_order_relaxed) / double(count()) : 0.0; }
  // The q-quantile (0..1) as the upper edge of its bin [µs]; the exact max for q = 1.
  double quantile(double q) const noexcept;
  // Ticks above a threshold [µs].
  uint64_t countAbove(double us) const noexcept;
  size_t binCount() const noexcept { return size_t(max_us_) + 2; }
  // Ticks in bin b: [b, b+1) µs, the last bin is the overflow.
  uint64_t bin(size_t b) const noexcept { return bins_[b].load(std::memory_order_relaxed); }

 private:
  static void bump(std::atomic<uint64_t>& a, uint64_t n) noexcept {
    a.store(a.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }
  uint32_t max_us_;
  std::unique_ptr<std::atomic<uint64_t>[]> bins_;
  std::atomic<uint64_t> count_{0};
  std::atomic<double> max_{0.0}, sum_{0.0};
};

}  // namespace microsim
