#include "rt/histogram.h"

#include <algorithm>
#include <cmath>

namespace microsim {

Histogram::Histogram(uint32_t max_us) : max_us_(max_us), bins_(new std::atomic<uint64_t>[size_t(max_us) + 2]) { clear(); }

Histogram::Histogram(const Histogram& o) : max_us_(o.max_us_), bins_(new std::atomic<uint64_t>[o.binCount()]) { *this = o; }

Histogram& Histogram::operator=(const Histogram& o) {
  if (this == &o) return *this;
  if (o.max_us_ != max_us_) {
    max_us_ = o.max_us_;
    bins_.reset(new std::atomic<uint64_t>[o.binCount()]);
  }
  for (size_t b = 0; b < binCount(); ++b) bins_[b].store(o.bin(b), std::memory_order_relaxed);
  count_.store(o.count(), std::memory_order_relaxed);
  max_.store(o.max(), std::memory_order_relaxed);
  sum_.store(o.sum_.load(std::memory_order_relaxed), std::memory_order_relaxed);
  return *this;
}

double Histogram::quantile(double q) const noexcept {
  // The bins' own total, so that a reader racing the writer ranks against the bins it
  // reads, not a count from a moment later.
  uint64_t total = 0;
  for (size_t b = 0; b < binCount(); ++b) total += bin(b);
  if (total == 0) return 0.0;
  if (q >= 1.0) return max();
  const uint64_t rank = std::max<uint64_t>(uint64_t(std::ceil(q * double(total))), 1);
  uint64_t seen = 0;
  for (size_t b = 0; b < binCount(); ++b) {
    seen += bin(b);
    if (seen >= rank) return std::min(double(b + 1), max());
  }
  return max();
}

uint64_t Histogram::countAbove(double us) const noexcept {
  uint64_t n = 0;
  for (size_t b = size_t(std::max(0.0, us)); b < binCount(); ++b) n += bin(b);
  return n;
}

void Histogram::clear() noexcept {
  for (size_t b = 0; b < binCount(); ++b) bins_[b].store(0, std::memory_order_relaxed);
  count_.store(0, std::memory_order_relaxed);
  max_.store(0.0, std::memory_order_relaxed);
  sum_.store(0.0, std::memory_order_relaxed);
}

}  // namespace microsim
