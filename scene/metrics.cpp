#include "scene/metrics.h"

#include <algorithm>
#include <cmath>

namespace microsim {

MetricsAccumulator::MetricsAccumulator(const TissueTable& tissues, const LabelCounts& initial, double voxel_mm3,
                                       ScoringConfig cfg, double max_seconds)
    : tissues_(tissues), initial_(initial), voxel_mm3_(voxel_mm3), cfg_(cfg) {
  cfg_.window_s = std::max(cfg_.window_s, 0.1);
  max_windows_ = size_t(max_seconds / cfg_.window_s) + 1;
  closed_.reserve(max_windows_);
}

void MetricsAccumulator::begin(Running& r, double start_s, const RemovalCounts& removed) const noexcept {
  r = Running{};
  r.m.start_s = start_s;
  r.removed_at_start = removed;
}

void MetricsAccumulator::add(const MetricSample& s, const RemovalCounts& removed) noexcept {
  const double t = double(s.time_ns) * 1e-9;
  if (!started_) {
    begin(whole_, t, removed);
    begin(window_, t, removed);
    started_ = true;
  }
  // A window closes at each multiple of window_s after the start (kept while there is room).
  while (t >= window_.m.start_s + cfg_.window_s) {
    const double end = window_.m.start_s + cfg_.window_s;
    if (closed_.size() < max_windows_) closed_.push_back(finish(window_, removed_, end));
    begin(window_, end, removed_);
  }
  step(whole_, s);
  step(window_, s);
  removed_ = removed;
  last_ = s;
  have_last_ = true;
  end_s_ = t;
}

void MetricsAccumulator::step(Running& r, const MetricSample& s) const noexcept {
  if (s.paused) return;
  const double dt = double(s.dt_ns) * 1e-9;
  SessionMetrics& m = r.m;
  m.active_seconds += dt;
  if (have_last_ && !last_.paused) {
    // The tool's path while it is live (a safe state's jump back is not travel).
    if (!s.safe && !last_.safe) {
      const double dx = s.tool_scene_mm[0] - last_.tool_scene_mm[0], dy = s.tool_scene_mm[1] - last_.tool_scene_mm[1],
                   dz = s.tool_scene_mm[2] - last_.tool_scene_mm[2];
      m.path_length_mm += std::sqrt(dx * dx + dy * dy + dz * dz);
    }
  }
  // A press: down now, up at the tick before (or the session starts with it down). One
  // held through a pause is not counted again.
  if (s.cut_button && !(have_last_ && last_.cut_button)) m.cut_activations++;
  if (s.clutch && !(have_last_ && last_.clutch)) m.clutch_activations++;
  m.max_force_n = std::max(m.max_force_n, s.force_n);
  m.force_integral_n_s += s.force_n * dt;
  if (s.tissue != 0) {
    r.contact_ticks++;
    r.force_in_contact_sum += s.force_n;
    const TissueProps& p = tissues_[s.tissue];
    if (p.critical) {
      if (!have_last_ || last_.tissue != s.tissue || last_.paused) m.critical_contacts++;
      m.critical_contact_s += dt;
    }
    if (p.force_limit_n > 0.0 && s.force_n > p.force_limit_n) {
      m.over_limit_s += dt;
      if (s.tissue < kMetricLabels) m.over_limit_s_per_label[s.tissue] += dt;
    }
  }
}

SessionMetrics MetricsAccumulator::finish(const Running& r, const RemovalCounts& removed, double end_s) const noexcept {
  SessionMetrics m = r.m;
  m.seconds = end_s - m.start_s;
  uint64_t target = 0, target_removed = 0, healthy = 0, approach = 0, critical = 0;
  for (int l = 1; l < 256; ++l) {
    const uint64_t got = removed.removed[l] - r.removed_at_start.removed[l];
    if (l < kMetricLabels) m.removed_mm3[size_t(l)] = double(got) * voxel_mm3_;
    const TissueProps& p = tissues_[uint8_t(l)];
    if (p.target) {
      target += initial_[size_t(l)];
      target_removed += got;
    } else if (p.approach) {
      approach += got;
    } else {
      healthy += got;
      if (p.critical) critical += got;
    }
  }
  m.tumour_removed_mm3 = double(target_removed) * voxel_mm3_;
  // Removal counts go on across resets (harm done before one stays counted); the tumour
  // removed twice over is still all of it.
  m.tumour_removed_fraction = target ? std::min(1.0, double(target_removed) / double(target)) : 0.0;
  m.healthy_removed_mm3 = double(healthy) * voxel_mm3_;
  m.approach_removed_mm3 = double(approach) * voxel_mm3_;
  m.mean_force_n = r.contact_ticks ? r.force_in_contact_sum / double(r.contact_ticks) : 0.0;
  m.tumour_per_path_mm3_per_mm = m.path_length_mm > 0.0 ? m.tumour_removed_mm3 / m.path_length_mm : 0.0;
  // The scores (docs/METRICS.md).
  auto spent = [](double used, double budget) { return budget > 0.0 ? used / budget : 0.0; };
  m.quality = 100.0 * m.tumour_removed_fraction;
  m.safety = 100.0 * std::max(0.0, 1.0 - spent(m.healthy_removed_mm3, cfg_.healthy_budget_mm3) -
                                       spent(m.over_limit_s, cfg_.over_limit_budget_s) -
                                       spent(double(m.critical_contacts), cfg_.contact_budget));
  m.efficiency = cfg_.efficiency_ref_mm3_per_mm > 0.0
                     ? 100.0 * std::min(1.0, m.tumour_per_path_mm3_per_mm / cfg_.efficiency_ref_mm3_per_mm)
                     : 0.0;
  m.critical_removed_mm3 = double(critical) * voxel_mm3_;
  m.composite = compositeScore(m, cfg_);
  return m;
}

double compositeScore(const SessionMetrics& m, const ScoringConfig& cfg) noexcept {
  // The composite weighs the harm against the work done: the tumour removed, scaled down
  // by the healthy tissue lost per mm³ of tumour (a critical tissue's counted
  // critical_weight times, and each mL of blood lost as blood_harm_mm3_per_ml), the time
  // over the force limits and the critical contacts, and (a little) by efficiency.
  // Nothing removed scores 0.
  const double harm_mm3 = m.healthy_removed_mm3 + (cfg.critical_weight - 1.0) * m.critical_removed_mm3 +
                          cfg.blood_harm_mm3_per_ml * m.blood_loss_ml;
  const double tumour_mm3 = m.tumour_removed_fraction > 0.0 ? m.tumour_removed_mm3 : 0.0;
  const double ratio = harm_mm3 / std::max(tumour_mm3, 1e-3);
  const auto halving = [](double used, double ref) { return ref > 0.0 ? 1.0 / (1.0 + used / ref) : 1.0; };
  return 100.0 * m.tumour_removed_fraction * halving(ratio, cfg.harm_ratio_ref) * halving(m.over_limit_s, cfg.over_limit_budget_s) *
         halving(double(m.critical_contacts), cfg.contact_budget) *
         (1.0 - cfg.efficiency_share + cfg.efficiency_share * m.efficiency / 100.0);
}

void addBloodLoss(SessionMetrics& m, double blood_loss_ml, const ScoringConfig& cfg) noexcept {
  m.blood_loss_ml = blood_loss_ml;
  m.composite = compositeScore(m, cfg);
}

SessionMetrics MetricsAccumulator::total() const noexcept {
  if (!started_) return finish(Running{}, removed_, 0.0);
  return finish(whole_, removed_, end_s_);
}

std::vector<SessionMetrics> MetricsAccumulator::windows() const {
  std::vector<SessionMetrics> w = closed_;
  if (started_ && end_s_ > window_.m.start_s) w.push_back(finish(window_, removed_, end_s_));
  return w;
}

}  // namespace microsim
