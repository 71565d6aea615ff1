#include "render/frame_governor.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace microsim {
namespace {

constexpr double kAlpha = 0.3;       // the frame cost's exponential mean
constexpr double kHigh = 1.0;        // over this share of the budget: down
constexpr double kTarget = 0.8;      // down to what should cost this share
constexpr double kLow = 0.75;        // under this share for a while: up a step
constexpr double kUpTarget = 0.85;   // if the step up should cost under this share
constexpr int kMeasureFrames = 3;    // frames at a new scale before it is judged
constexpr double kUpHoldS = 0.5;     // cheap for this long before a step up

}  // namespace

FrameGovernor::FrameGovernor(GovernorConfig cfg) noexcept : cfg_(cfg) {
  cfg_.max_scale = std::clamp(cfg_.max_scale, kStep, 1.0);
  cfg_.min_scale = std::clamp(cfg_.min_scale, kStep, cfg_.max_scale);
  cfg_.budget_ms = std::max(cfg_.budget_ms, 1.0);
  scale_ = cfg_.max_scale;
}

void FrameGovernor::setScale(double s) noexcept {
  s = std::clamp(s, cfg_.min_scale, cfg_.max_scale);
  if (s == scale_) return;
  scale_ = s;
  since_change_ = 0;
  cheap_frames_ = 0;
  stats_.changes++;
}

void FrameGovernor::frameDone(double frame_ms, double drawn_scale, bool changed) noexcept {
  stats_.frames++;
  stats_.histogram[std::clamp(int(std::lround(drawn_scale / kStep)), 0, 16)]++;
  stats_.min_scale = std::min(stats_.min_scale, drawn_scale);
  if (changed) {
    unchanged_ = 0;
    settled_ = false;
  } else if (unchanged_ < (1 << 30)) {
    ++unchanged_;
  }
  if (!settled_ && !changed && unchanged_ >= cfg_.settle_frames) {
    // Nothing moves: the next frame draws the picture at full quality, and it stays.
    settled_ = true;
    stats_.settles++;
    stats_.last_change_to_settle_s = double(unchanged_) * cfg_.budget_ms * 1e-3;
    return;
  }
  // Only frames drawn at the governed scale, with something to draw, teach it the cost
  // (a settled picture drawn at full scale is not the load it governs).
  if (!cfg_.enabled || !changed || drawn_scale != scale_) return;
  mean_ms_ = since_change_ == 0 ? frame_ms : (1.0 - kAlpha) * mean_ms_ + kAlpha * frame_ms;
  ++since_change_;
  const double budget = cfg_.budget_ms;
  const int up_hold = std::max(1, int(std::lround(kUpHoldS * 1000.0 / budget)));
  if (scale_ <= cfg_.min_scale && mean_ms_ > kHigh * budget) {
    stats_.at_floor++;
    if (++over_floor_frames_ >= 2 * up_hold && !floor_warned_) floor_warned_ = floor_warning_ = true;
  } else {
    over_floor_frames_ = 0;
  }
  if (since_change_ < kMeasureFrames) return;
  if (mean_ms_ > kHigh * budget) {
    // Pixels cost in proportion to the area: down to what should fit, on the grid.
    const double wanted = scale_ * std::sqrt(kTarget * budget / mean_ms_);
    setScale(std::min(scale_ - kStep, std::floor(wanted / kStep) * kStep));
    return;
  }
  cheap_frames_ = mean_ms_ < kLow * budget ? cheap_frames_ + 1 : 0;
  if (cheap_frames_ >= up_hold && scale_ < cfg_.max_scale) {
    const double up = std::min(cfg_.max_scale, scale_ + kStep);
    if (mean_ms_ * (up * up) / (scale_ * scale_) < kUpTarget * budget) setScale(up);
    else cheap_frames_ = 0;
  }
}

bool FrameGovernor::takeFloorWarning() noexcept { return std::exchange(floor_warning_, false); }

double FrameGovernor::Stats::p50() const noexcept {
  uint64_t seen = 0;
  for (int k = 0; k <= 16; ++k) {
    seen += histogram[k];
    if (2 * seen >= frames && frames > 0) return k * kStep;
  }
  return 1.0;
}

}  // namespace microsim
