#pragma once
// The frame-time governor: dynamic resolution for the microscope's eyes. From the cost
// of recent frames it picks the scale the eyes are rendered at (then scaled up to the
// window), so that a frame stays within its budget (a 30 Hz period by default): frame
// rate first, quality second, on any machine. When the scene stops changing (no cut, no
// tool motion, no change of view) it settles: the next frame is drawn at full scale, and
// the picture stays so until something changes.
//
// The cost model is a frame's fixed part plus a part in proportion to the pixels drawn
// (scale squared); both are followed by an exponential mean of the frames drawn since
// the last change of scale. Hysteresis: the scale goes down at once when frames run over
// the budget, but up only when the frames at the current scale have stayed under 75 % of
// it for half a second, and only by a step; scales are multiples of 1/16. So a steady
// load gives a steady scale, never a flicker from frame to frame.
//
// Render thread: noexcept, no allocation, O(1) per frame. No GL (the loop resizes the
// eyes' targets when scale() changes).
#include <cstdint>

namespace microsim {

struct GovernorConfig {
  bool enabled = true;       // --governor off: the scale stays at max_scale
  double budget_ms = 1000.0 / 30.0;  // a frame's budget [ms] (--frame-rate HZ)
  double min_scale = 0.25;   // the floor (--min-render-scale)
  double max_scale = 1.0;    // the ceiling: full quality (--render-scale)
  int settle_frames = 6;     // unchanged frames before the picture settles at max_scale
};

class FrameGovernor {
 public:
  static constexpr double kStep = 1.0 / 16.0;

  explicit FrameGovernor(GovernorConfig cfg = {}) noexcept;

  // The scale to draw the next frame's eyes at, in [min_scale, max_scale].
  double scale() const noexcept { return settled_ ? cfg_.max_scale : scale_; }
  // True while the picture is settled (drawn at max_scale, nothing changed since).
  bool settled() const noexcept { return settled_; }
  // After each frame: what it cost [ms], the scale its eyes were drawn at, and whether
  // anything in the scene changed this frame (a cut, the tool, the view).
  void frameDone(double frame_ms, double drawn_scale, bool changed) noexcept;

  // Once, the first frame where even the floor could not hold the budget for a second.
  bool takeFloorWarning() noexcept;

  struct Stats {
    uint64_t frames = 0;
    uint64_t at_floor = 0;         // frames drawn at min_scale while it was not enough
    uint64_t changes = 0;          // changes of scale
    uint64_t settles = 0;          // times the picture settled at full scale
    double min_scale = 1.0;        // the lowest scale drawn
    double last_change_to_settle_s = 0.0;  // from the last change in the scene to the settled picture
    uint64_t histogram[17] = {};   // frames drawn at each scale k/16 (index k)
    double p50() const noexcept;   // the median scale drawn
  };
  const Stats& stats() const noexcept { return stats_; }
  const GovernorConfig& config() const noexcept { return cfg_; }

 private:
  void setScale(double s) noexcept;
  GovernorConfig cfg_;
  double scale_ = 1.0;
  bool settled_ = false;
  int unchanged_ = 0;           // frames since the scene last changed
  int since_change_ = 0;        // frames at the current scale
  int cheap_frames_ = 0;        // consecutive frames under 75 % of the budget
  int over_floor_frames_ = 0;   // consecutive frames over budget at the floor
  bool floor_warned_ = false, floor_warning_ = false;
  double mean_ms_ = 0.0;        // at the current scale
  Stats stats_;
};

}  // namespace microsim
