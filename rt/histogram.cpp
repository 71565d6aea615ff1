#include "rt/histogram.h"

#include <algorithm>
#include <cmath>

namespace microsim {

double Histogram::quantile(double q) const noexcept {
  if (count_ == 0) return 0.0;
  if (q >= 1.0) return max_;
  const uint64_t rank = uint64_t(std::ceil(q * double(count_)));
  uint64_t seen = 0;
  for (size_t b = 0; b < bins_.size(); ++b) {
    seen += bins_[b];
    if (seen >= std::max<uint64_t>(rank, 1)) return std::min(double(b + 1), max_);
  }
  return max_;
}

uint64_t Histogram::countAbove(double us) const noexcept {
  uint64_t n = 0;
  for (size_t b = size_t(std::max(0.0, us)); b < bins_.size(); ++b) n += bins_[b];
  return n;
}

void Histogram::clear() noexcept {
  std::fill(bins_.begin(), bins_.end(), 0);
  count_ = 0;
  max_ = sum_ = 0.0;
}

}  // namespace microsim
