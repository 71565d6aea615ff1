#pragma once
// What the trainee and the instructor read (Dear ImGui, drawn by Screens):
// - the trainee's HUD, small, in a corner of each eye: elapsed time, a force gauge [N]
//   coloured against the touched tissue's force limit, warnings (force held over the
//   limit; the tool tip near a critical structure), the footswitch and the clutch, and
//   the help overlay listing the keys;
// - the supervisor console: the wider view; the live score and its parts; force and
//   tissue removed over the last 60 s; the haptic loop's health; and the controls
//   (pause, reset, hide and show tissues, the trainee's projection), which push
//   ControlCommands like the keys do.
// Main thread: update() once a frame, then the draw calls; allocates.
#include <deque>
#include <string>
#include <vector>

#include "rt/haptic_loop.h"
#include "rt/sim/controls.h"
#include "scene/fluid/operating_field.h"
#include "render/camera.h"
#include "render/transfer_function.h"
#include "rt/sim/screens.h"
#include "scene/tissue.h"

namespace microsim {

struct SessionUiConfig {
  const TissueTable* tissues = nullptr;
  std::vector<uint8_t> labels;      // the labels the scan holds (the console's hide/show list)
  double warn_distance_mm = 3.0;    // the tool tip this near a critical structure: a warning
  double over_limit_warn_s = 0.5;   // force over the tissue's limit this long: a warning
  double plot_seconds = 60.0;
  std::string trainee, scenario;
  std::vector<std::string> tool_names;  // the scenario's instruments (the HUD names the one in hand)
};

// What the main thread knows of the session besides the haptic snapshots.
struct SessionHealth {
  double period_error_p99_us = 0.0;
  double fps = 0.0;
  uint64_t edits_lost = 0, recording_dropped = 0;
  bool recording = false;
  double render_scale = 1.0;  // the eyes' (the frame-time governor's pick)
  bool field = false;         // the operating field runs: its figures so far
  FieldMetrics field_metrics;
};

class SessionUi final : public ScreenContent {
 public:
  SessionUi(SessionUiConfig cfg, ControlQueue& controls);
  // The snapshots the haptic thread pushed since the last frame (oldest first), the
  // tool's distance to the nearest critical structure [mm] (< 0: none near), and the
  // view's state for the controls.
  void update(const std::vector<LiveSnapshot>& snaps, double critical_distance_mm, const SessionHealth& health,
              const TransferFunction& tf, Projection projection);
  void toggleHelp() noexcept { help_ = !help_; }
  void toggleHud() noexcept { hud_ = !hud_; }
  bool warningShown() const noexcept { return over_limit_warning_ || near_warning_; }

  void drawHud(const WindowRect& eye_area, int eye) override;
  void drawConsole(const WindowRect& area, void* supervisor_view, glm::ivec2 view_size) override;

 private:
  void drawScore();
  void drawPlots();
  void drawHealth();
  void drawControls();
  SessionUiConfig cfg_;
  ControlQueue& controls_;
  LiveSnapshot last_;
  SessionHealth health_;
  double critical_mm_ = -1.0, over_since_s_ = -1.0;
  bool over_limit_warning_ = false, near_warning_ = false, help_ = false, hud_ = true;
  std::vector<bool> visible_;  // per cfg_.labels
  Projection projection_ = Projection::kPerspective;
  struct Point {
    float t, force_n, tumour_pct, healthy_mm3;
  };
  std::deque<Point> history_;
  std::vector<float> plot_;  // scratch for one plot
};

}  // namespace microsim
