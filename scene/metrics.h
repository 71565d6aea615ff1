#pragma once
// The session's metrics (definitions and sources in docs/METRICS.md), in NeuroVR's
// three groups: quality (tumour removed), safety (healthy tissue removed, contacts with
// critical structures, force, time over each tissue's force limit) and efficiency
// (time, tool-tip path, tumour removed per path, cut and clutch activations), over the
// whole session and over fixed windows (5 s by default), and a composite score.
//
// Fed one sample per haptic tick, with the removal counts so far. The haptic thread
// feeds one live (HapticSinks::metrics), a replay feeds one from a recording: the
// same samples give the same metrics, bit for bit. add() is noexcept and does not
// allocate (the windows are reserved in the constructor); total() and windows() are
// read after the last add() (or by the thread that adds). Units: s, mm, mm³, N.
#include <array>
#include <cstdint>
#include <vector>

#include "scene/cutting.h"
#include "scene/scoring.h"
#include "scene/tissue.h"

namespace microsim {

// How the composite score weighs its parts (the scenario's "scoring" block).
struct ScoringConfig {
  double window_s = 5.0;
  // Safety falls from 100 to 0 as any of these is spent (they add up); the composite
  // score is halved by a whole over_limit_budget_s or contact_budget (docs/METRICS.md).
  double healthy_budget_mm3 = 500.0;  // healthy tissue removed
  double over_limit_budget_s = 10.0;  // time over the tissues' force limits
  double contact_budget = 10.0;       // contacts with critical structures
  // The composite: healthy tissue removed per mm³ of tumour removed that halves it, what
  // a mm³ of a critical tissue (the vessel) counts as, and the share of the score that
  // efficiency can take away.
  double harm_ratio_ref = 0.25;
  double critical_weight = 10.0;
  // A mL of blood lost counts as this much healthy tissue removed [mm³ per mL].
  double blood_harm_mm3_per_ml = 100.0;
  double efficiency_share = 0.25;
  // Efficiency is 100 at this much tumour removed per mm of tool-tip path.
  double efficiency_ref_mm3_per_mm = 2.0;
};

// One haptic tick as the metrics see it.
struct MetricSample {
  int64_t time_ns = 0;        // the session's time base
  int64_t dt_ns = 0;          // since the previous tick
  double tool_scene_mm[3] = {};  // tool tip (proxy)
  double force_n = 0.0;       // magnitude of the force commanded
  uint8_t tissue = 0;         // label in contact (0: none)
  bool cut_button = false;    // the cut button (or the footswitch) is down
  bool clutch = false;
  bool paused = false;        // paused ticks count for nothing but time
  bool safe = false;          // safe state: no tool motion counted
};

inline constexpr int kMetricLabels = 16;  // labels 0..15 are reported one by one; higher ones only in the sums

struct SessionMetrics {
  double start_s = 0.0, seconds = 0.0;  // the span covered
  double active_seconds = 0.0;          // not paused
  // quality
  double tumour_removed_fraction = 0.0, tumour_removed_mm3 = 0.0;
  // safety
  double healthy_removed_mm3 = 0.0, approach_removed_mm3 = 0.0;
  std::array<double, kMetricLabels> removed_mm3{};     // per label
  uint32_t critical_contacts = 0;                      // contacts begun with a critical tissue (the vessel)
  double critical_contact_s = 0.0;
  double max_force_n = 0.0, mean_force_n = 0.0;        // mean over the ticks in contact
  double force_integral_n_s = 0.0;                     // the sum of force over time
  double over_limit_s = 0.0;                           // in contact with a tissue over its force limit
  std::array<double, kMetricLabels> over_limit_s_per_label{};
  // efficiency
  double path_length_mm = 0.0;
  double tumour_per_path_mm3_per_mm = 0.0;
  uint32_t cut_activations = 0, clutch_activations = 0;
  double critical_removed_mm3 = 0.0;                   // of critical tissue (the vessel), also in healthy
  double blood_loss_ml = 0.0;                          // the operating field's (addBloodLoss); 0 without one
  // scores, 0..100
  double quality = 0.0, safety = 0.0, efficiency = 0.0, composite = 0.0;
};

// The composite score of m's figures (docs/METRICS.md). Pure.
double compositeScore(const SessionMetrics& m, const ScoringConfig& cfg) noexcept;
// The operating field's blood loss [mL] into m, and the composite again with it.
void addBloodLoss(SessionMetrics& m, double blood_loss_ml, const ScoringConfig& cfg) noexcept;

class MetricsAccumulator {
 public:
  // Setup: reserves room for max_seconds of windows. initial: the label counts at the
  // start (for the tumour fraction); voxel_mm3: one voxel's volume.
  MetricsAccumulator(const TissueTable& tissues, const LabelCounts& initial, double voxel_mm3, ScoringConfig cfg,
                     double max_seconds = 4 * 3600.0);
  void add(const MetricSample& s, const RemovalCounts& removed_so_far) noexcept;
  SessionMetrics total() const noexcept;
  // The closed windows, then the one in progress.
  std::vector<SessionMetrics> windows() const;
  const ScoringConfig& config() const noexcept { return cfg_; }

 private:
  struct Running {
    SessionMetrics m;
    RemovalCounts removed_at_start;
    uint64_t contact_ticks = 0;
    double force_in_contact_sum = 0.0;
  };
  void begin(Running& r, double start_s, const RemovalCounts& removed) const noexcept;
  void step(Running& r, const MetricSample& s) const noexcept;
  SessionMetrics finish(const Running& r, const RemovalCounts& removed, double end_s) const noexcept;
  const TissueTable& tissues_;
  LabelCounts initial_;
  double voxel_mm3_;
  ScoringConfig cfg_;
  Running whole_, window_;
  std::vector<SessionMetrics> closed_;
  size_t max_windows_;
  RemovalCounts removed_{};  // the latest counts seen
  bool started_ = false, have_last_ = false;
  MetricSample last_;
  double end_s_ = 0.0;
};

}  // namespace microsim
