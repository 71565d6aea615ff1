#pragma once
// A fixed histogram of durations in microseconds: 1 µs bins up to `max_us`, one
// overflow bin, and the exact maximum. Bins are allocated at construction; add() is
// noexcept and allocation-free (haptic thread).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace microsim {

class Histogram {
 public:
  explicit Histogram(uint32_t max_us = 20000) : bins_(size_t(max_us) + 2, 0), max_us_(max_us) {}
  void add(double us) noexcept {
    if (!(us >= 0.0)) us = 0.0;
    const uint64_t b = us >= double(max_us_) + 1.0 ? max_us_ + 1 : uint64_t(us);
    bins_[b]++;
    ++count_;
    if (us > max_) max_ = us;
    sum_ += us;
  }
  uint64_t count() const noexcept { return count_; }
  double max() const noexcept { return max_; }
  double mean() const noexcept { return count_ ? sum_ / double(count_) : 0.0; }
  // The q-quantile (0..1) as the upper edge of its bin [µs]; the exact max for q = 1.
  double quantile(double q) const noexcept;
  // Ticks above a threshold [µs].
  uint64_t countAbove(double us) const noexcept;
  const std::vector<uint64_t>& bins() const noexcept { return bins_; }
  void clear() noexcept;

 private:
  std::vector<uint64_t> bins_;
  uint32_t max_us_;
  uint64_t count_ = 0;
  double max_ = 0.0, sum_ = 0.0;
};

}  // namespace microsim
