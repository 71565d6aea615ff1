#include "scene/volume_window.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace microsim {

IntensityWindow defaultWindow(std::span<const float> values, bool integral) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float v : values) {
    if (std::isnan(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!(lo <= hi)) return {};  // all NaN or empty
  if (integral && lo >= 0.0f && hi <= 255.0f) return {};
  if (hi == lo) return {double(lo), double(lo) + 1.0};
  return {double(lo), double(hi)};
}

std::vector<uint8_t> applyWindow(std::span<const float> values, IntensityWindow w) {
  std::vector<uint8_t> out(values.size());
  const double scale = 255.0 / (w.hi - w.lo);
  for (size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (std::isnan(v)) {
      out[i] = 0;
      continue;
    }
    const double s = std::round((v - w.lo) * scale);
    out[i] = uint8_t(std::clamp(s, 0.0, 255.0));
  }
  return out;
}

}  // namespace microsim
