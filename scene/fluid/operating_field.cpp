#include "scene/fluid/operating_field.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "scene/checksum.h"

namespace microsim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint8_t kCleared = 3;   // a source a reset took away (counted as opened, never as open)
constexpr double kOozeFedS = 0.25;  // an ooze dies away once no cut has fed it for this long [s]
constexpr double kOozeStops = 0.02; // and stops below this share of its tissue's most

}  // namespace

OperatingField::OperatingField(const Llo& start, const TissueTable& tissues, const FieldConfig& cfg, size_t worn_bricks)
    : start_(start),
      tissues_(tissues),
      cfg_(cfg),
      llo_(start),
      material_(llo_, worn_bricks),
      grid_(start, tissues),
      flow_(start.meta().dims, start.meta().spacing_mm, -cfg.gravity),
      spacing_(start.meta().spacing_mm) {
  voxel_ml_ = spacing_.x * spacing_.y * spacing_.z * 1e-3;
}

glm::dvec3 OperatingField::centreOf(uint32_t i) const noexcept { return (glm::dvec3(grid_.voxelOf(i)) + 0.5) * spacing_; }

void OperatingField::apply(const CutRecord& r) {
  switch (r.kind) {
    case CutRecord::kReset: reset(); break;
    case CutRecord::kField: step(r); break;
    default: cut(r); break;
  }
}

void OperatingField::cut(const CutRecord& r) {
  const RemovalCounts before = removed_;
  (void)applyCut(llo_, &material_, tissues_, r, removed_);
  if (removed_.voxels_touched == before.voxels_touched) return;
  const glm::dvec3 c = glm::dvec3(r.centre_mm[0], r.centre_mm[1], r.centre_mm[2]) / spacing_;
  const glm::dvec3 reach = glm::dvec3(double(r.radius_mm)) / spacing_ + 2.0;
  newly_.clear();
  grid_.refresh(llo_, glm::ivec3(glm::floor(c - reach)), glm::ivec3(glm::ceil(c + reach)) + 1, &newly_);
  openSources(r, before, newly_, clock(r));
}

void OperatingField::openSources(const CutRecord& r, const RemovalCounts& before, const std::vector<uint32_t>& newly, double t) {
  const glm::dvec3 centre(r.centre_mm[0], r.centre_mm[1], r.centre_mm[2]);
  const double voxel_mm3 = voxel_ml_ * 1e3;
  for (int l = 1; l < 256; ++l) {
    if (removed_.removed[l] <= before.removed[l]) continue;
    const TissueProps& tp = tissues_[uint8_t(l)];
    if (!tp.bleeds()) continue;
    // Where: the voxel of this tissue the cut opened nearest its centre, on the stump
    // (beside what is left of the tissue) where there is one.
    int64_t best = -1;
    double best_d = 1e300;
    for (int pass = 0; pass < 2 && best < 0; ++pass)
      for (uint32_t i : newly) {
        if (grid_.startLabel(i) != l || (pass == 0 && !besideTissue(i, uint8_t(l)))) continue;
        const double d = glm::length(centreOf(i) - centre);
        if (d < best_d) {
          best_d = d;
          best = i;
        }
      }
    if (best < 0) continue;
    const glm::dvec3 at = centreOf(uint32_t(best));
    const bool vessel = tp.bleed_velocity_mm_s > 0.0;
    BleedingSource* near = nullptr;
    // A vessel cut through by one tool is one source (its lumen's flow), however wide the cut.
    const double merge = cfg_.merge_mm + (vessel ? 2.0 * double(r.radius_mm) : 0.0);
    for (BleedingSource& s : sources_)
      if (s.state == BleedingSource::kOpen && s.label == l &&
          glm::length(glm::dvec3(s.at_mm[0], s.at_mm[1], s.at_mm[2]) - at) <= merge)
        near = &s;
    const double removed_mm3 = double(removed_.removed[l] - before.removed[l]) * voxel_mm3;
    if (near) {
      // The cut went on past the spot: it bleeds from the stump the cut has left.
      if (!besideTissue(near->voxel, uint8_t(l)) && besideTissue(uint32_t(best), uint8_t(l))) {
        near->voxel = uint32_t(best);
        for (int a = 0; a < 3; ++a) near->at_mm[a] = float(at[a]);
      }
      if (!vessel) {
        near->flow_ml_s = std::min(tp.ooze_max_ml_per_s, near->flow_ml_s + tp.ooze_ml_per_s_per_mm3 * removed_mm3);
        near->fed_s = t;
      }
      continue;
    }
    BleedingSource s;
    s.voxel = uint32_t(best);
    for (int a = 0; a < 3; ++a) s.at_mm[a] = float(at[a]);
    s.label = uint8_t(l);
    s.vessel = vessel;
    s.flow_ml_s = vessel ? tp.bleed_velocity_mm_s * kPi * cfg_.vessel_radius_mm * cfg_.vessel_radius_mm * 1e-3
                         : std::min(tp.ooze_max_ml_per_s, tp.ooze_ml_per_s_per_mm3 * removed_mm3);
    s.opened_s = t;
    s.fed_s = t;
    sources_.push_back(s);
    m_.sources_opened++;
  }
}

bool OperatingField::besideTissue(uint32_t i, uint8_t label) const noexcept {
  const glm::ivec3 v = grid_.voxelOf(i);
  for (int a = 0; a < 3; ++a)
    for (int d = -1; d <= 1; d += 2) {
      glm::ivec3 n = v;
      n[a] += d;
      if (!grid_.inside(n)) continue;
      const size_t j = grid_.index(n.x, n.y, n.z);
      if (grid_.startLabel(j) == label && !(grid_[j] & (FieldGrid::kCavity | FieldGrid::kOutside))) return true;
    }
  return false;
}

int OperatingField::poolAt(uint32_t voxel) const noexcept {
  auto it = std::lower_bound(wet_.begin(), wet_.end(), voxel, [](const WetVoxel& w, uint32_t i) { return w.index < i; });
  return it != wet_.end() && it->index == voxel ? int(it->pool) : -1;
}

int OperatingField::poolNear(glm::dvec3 at_mm, double radius_mm) const noexcept {
  const glm::ivec3 lo = glm::max(glm::ivec3(glm::floor((at_mm - radius_mm) / spacing_)), glm::ivec3(0));
  const glm::ivec3 hi = glm::min(glm::ivec3(glm::floor((at_mm + radius_mm) / spacing_)), grid_.dims() - 1);
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        if (glm::length((glm::dvec3(x, y, z) + 0.5) * spacing_ - at_mm) > radius_mm) continue;
        const int p = poolAt(uint32_t(grid_.index(x, y, z)));
        if (p >= 0) return p;
      }
  return -1;
}

double OperatingField::wetShare(glm::dvec3 at_mm, double radius_mm) const noexcept {
  const glm::ivec3 lo = glm::max(glm::ivec3(glm::floor((at_mm - radius_mm) / spacing_)), glm::ivec3(0));
  const glm::ivec3 hi = glm::min(glm::ivec3(glm::floor((at_mm + radius_mm) / spacing_)), grid_.dims() - 1);
  int in = 0, wet = 0;
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        if (glm::length((glm::dvec3(x, y, z) + 0.5) * spacing_ - at_mm) > radius_mm) continue;
        const uint32_t i = uint32_t(grid_.index(x, y, z));
        if (!(grid_[i] & (FieldGrid::kCavity | FieldGrid::kOutside))) continue;  // the tissue it touches is the haptics'
        ++in;
        auto it = std::lower_bound(wet_.begin(), wet_.end(), i, [](const WetVoxel& w, uint32_t k) { return w.index < k; });
        if (it != wet_.end() && it->index == i && it->fill >= 0.5f) ++wet;
      }
  return in > 0 ? double(wet) / double(in) : 0.0;
}

int OperatingField::pourAt(uint32_t voxel, int hint) {
  if (hint >= 0 && size_t(hint) < pools_.size()) return hint;
  const int p = poolAt(voxel);
  if (p >= 0) return p;
  Pool n;
  n.seed = voxel;
  pools_.push_back(n);
  return int(pools_.size() - 1);
}

int64_t OperatingField::dropToCavity(glm::dvec3 at_mm) const noexcept {
  const double step = 0.5 * std::min({spacing_.x, spacing_.y, spacing_.z});
  for (int k = 0; k < 4000; ++k) {
    const glm::ivec3 v(glm::floor((at_mm + cfg_.gravity * (step * k)) / spacing_));
    if (!grid_.inside(v)) continue;
    const uint8_t c = grid_[grid_.index(v.x, v.y, v.z)];
    if (c & FieldGrid::kCavity) return int64_t(grid_.index(v.x, v.y, v.z));
    if (!(c & FieldGrid::kOutside)) return -1;  // tissue: it runs off the surface
  }
  return -1;
}

double OperatingField::holdDistance(const BleedingSource& s, glm::dvec3 tip, double reach, glm::dvec3* held) const noexcept {
  const glm::dvec3 spot(s.at_mm[0], s.at_mm[1], s.at_mm[2]);
  double best = glm::length(spot - tip);
  *held = spot;
  if (!s.vessel) return best;
  // A cut vessel bleeds from its whole open end: the cavity it left beside the vessel
  // still there, anywhere across the hole the cut made through it (the cut's merge
  // distance and the lumen, either side of its spot). The forceps on any of it seal it.
  const double extent = 2.0 * (cfg_.merge_mm + cfg_.vessel_radius_mm);
  const glm::ivec3 lo = glm::max(glm::ivec3(glm::floor((tip - reach) / spacing_)), glm::ivec3(0));
  const glm::ivec3 hi = glm::min(glm::ivec3(glm::floor((tip + reach) / spacing_)), grid_.dims() - 1);
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        const uint32_t i = uint32_t(grid_.index(x, y, z));
        if (!(grid_[i] & FieldGrid::kCavity) || grid_.startLabel(i) != s.label) continue;
        const glm::dvec3 c = centreOf(i);
        const double d = glm::length(c - tip);
        if (d >= best || glm::length(c - spot) > extent || !besideTissue(i, s.label)) continue;
        best = d;
        *held = c;
      }
  return best;
}

void OperatingField::charAround(glm::dvec3 at, double amount) {
  const uint8_t value = uint8_t(std::clamp(amount, 0.0, 1.0) * 255.0 + 0.5);
  const double r = 1.5;  // the bipolar's tines and the heat around them [mm]
  const glm::ivec3 lo = glm::max(glm::ivec3(glm::floor((at - r) / spacing_)), glm::ivec3(0));
  const glm::ivec3 hi = glm::min(glm::ivec3(glm::floor((at + r) / spacing_)), grid_.dims() - 1);
  std::vector<std::pair<uint32_t, uint8_t>> add;
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        if (glm::length((glm::dvec3(x, y, z) + 0.5) * spacing_ - at) > r) continue;
        const uint32_t i = uint32_t(grid_.index(x, y, z));
        if (grid_[i] & (FieldGrid::kCavity | FieldGrid::kOutside)) continue;  // only tissue chars
        add.push_back({i, value});
      }
  for (const auto& [i, v] : add) {
    auto it = std::lower_bound(char_.begin(), char_.end(), i, [](const auto& c, uint32_t k) { return c.first < k; });
    if (it != char_.end() && it->first == i) it->second = std::max(it->second, v);
    else char_.insert(it, {i, v});
  }
}

double OperatingField::clock(const CutRecord& r) noexcept {
  if (!clock_set_) {
    clock_origin_ns_ = r.time_ns;
    clock_origin_s_ = double(r.tick) * cfg_.period_s;
    clock_set_ = true;
  }
  return clock_origin_s_ + double(r.time_ns - clock_origin_ns_) * 1e-9;
}

void OperatingField::step(const CutRecord& r) {
  const double t = clock(r);
  const double dt = stepped_ ? t - last_step_s_ : double(cfg_.step_ticks) * cfg_.period_s;
  last_step_s_ = t;
  stepped_ = true;
  if (!(dt > 0.0)) return;
  const FieldTool& tool = cfg_.tools[std::min<size_t>(r.tool, cfg_.tools.size() - 1)];
  const glm::dvec3 tip(r.centre_mm[0], r.centre_mm[1], r.centre_mm[2]);
  const bool on = r.law & kFieldSwitchOn, irrigate = r.law & kFieldIrrigate;
  const double reach = tool.tip_radius_mm + cfg_.reach_mm;

  // The bipolar on a source, pedal down: its time there counts; lifted or moved, it starts again.
  BleedingSource* held = nullptr;
  glm::dvec3 held_at(0.0);
  if (on && tool.coagulate_s > 0.0) {
    double best = reach;
    for (BleedingSource& s : sources_) {
      if (s.state != BleedingSource::kOpen) continue;
      glm::dvec3 at;
      const double d = holdDistance(s, tip, reach, &at);
      if (d <= best) {
        best = d;
        held = &s;
        held_at = at;
      }
    }
  }
  for (BleedingSource& s : sources_) {
    if (&s != held) s.coag_s = 0.0;
    if (s.state != BleedingSource::kOpen) continue;
    if (&s == held) {
      s.coag_s += dt;
      charAround(held_at, s.coag_s / tool.coagulate_s);
      if (s.coag_s >= tool.coagulate_s) {
        s.state = BleedingSource::kCoagulated;
        s.controlled_s = t;
        s.flow_ml_s = 0.0;
        continue;
      }
    }
    const TissueProps& tp = tissues_[s.label];
    if (!s.vessel && t - s.fed_s > kOozeFedS) {
      s.flow_ml_s *= std::exp(-dt / tp.ooze_decay_s);
      if (s.flow_ml_s < kOozeStops * tp.ooze_max_ml_per_s) {
        s.state = BleedingSource::kStopped;
        s.controlled_s = t;
        s.flow_ml_s = 0.0;
        continue;
      }
    }
    const double ml = s.flow_ml_s * dt;
    m_.blood_loss_ml += ml;
    s.lost_ml += ml;
    s.pool = pourAt(s.voxel, s.pool);
    pools_[size_t(s.pool)].blood += ml / voxel_ml_;
  }
  if (irrigate) {
    const double ml = cfg_.irrigation_ml_per_s * dt;
    m_.rinse_ml += ml;
    const int64_t v = dropToCavity(tip);
    if (v >= 0) pools_[size_t(pourAt(uint32_t(v), -1))].saline += ml / voxel_ml_;
  }
  suction_fluid_ = 0.0;
  if (on && tool.blood_suction_ml_per_s > 0.0) {
    suction_fluid_ = wetShare(tip, reach);
    const int p = poolNear(tip, reach);
    if (p >= 0) {
      Pool& pool = pools_[size_t(p)];
      const double take = std::min(pool.total(), tool.blood_suction_ml_per_s * dt / voxel_ml_);
      const double share = pool.total() > 0.0 ? take / pool.total() : 0.0;
      m_.suctioned_ml += pool.blood * share * voxel_ml_;
      pool.blood -= pool.blood * share;
      pool.saline -= pool.saline * share;
    }
  }
  SettleResult sr;
  flow_.settle(grid_, pools_, wet_, remap_, sr);
  for (BleedingSource& s : sources_)
    if (s.pool >= 0) s.pool = size_t(s.pool) < remap_.size() ? remap_[size_t(s.pool)] : -1;
  m_.runoff_ml += sr.runoff_blood * voxel_ml_;
  if (grid_.rimCount() > 0 && 2 * sr.wet_rim >= grid_.rimCount()) m_.tumour_hidden_s += dt;
  m_.steps++;
  if (m_.steps % FieldSample::kEverySteps == 0) {
    int open = 0;
    for (const BleedingSource& src : sources_) open += src.state == BleedingSource::kOpen;
    history_.push_back({t, m_.blood_loss_ml, bloodMl(), m_.suctioned_ml, open});
  }
  makePicture();
}

void OperatingField::reset() {
  llo_.restoreFrom(start_);
  material_.clear();
  removed_ = RemovalCounts{};
  grid_.rebuild(llo_);
  pools_.clear();
  wet_.clear();
  char_.clear();
  for (BleedingSource& s : sources_)
    if (s.state == BleedingSource::kOpen) {
      s.state = kCleared;
      s.flow_ml_s = 0.0;
      s.pool = -1;
    }
  makePicture();
}

void OperatingField::makePicture() {
  picture_.clear();
  size_t c = 0;
  const auto addChar = [&](uint32_t upto) {
    for (; c < char_.size() && char_[c].first < upto; ++c) picture_.push_back({char_[c].first, 0, 0, char_[c].second});
  };
  for (const WetVoxel& w : wet_) {
    addChar(w.index);
    FieldVoxel v;
    v.index = w.index;
    v.fill = uint8_t(std::clamp(double(w.fill), 0.0, 1.0) * 255.0 + 0.5);
    const Pool& p = pools_[w.pool];
    v.blood = uint8_t(p.total() > 0.0 ? std::clamp(p.blood / p.total(), 0.0, 1.0) * 255.0 + 0.5 : 0.0);
    if (c < char_.size() && char_[c].first == w.index) v.charred = char_[c++].second;
    if (v.fill > 0 || v.charred > 0) picture_.push_back(v);
  }
  addChar(UINT32_MAX);
  version_++;
}

double OperatingField::bloodMl() const noexcept {
  double b = 0.0;
  for (const Pool& p : pools_) b += p.blood;
  return b * voxel_ml_;
}

double OperatingField::fluidMl() const noexcept {
  double b = 0.0;
  for (const Pool& p : pools_) b += p.total();
  return b * voxel_ml_;
}

FieldMetrics OperatingField::metrics() const {
  FieldMetrics m = m_;
  m.in_field_ml = bloodMl();
  int controlled = 0;
  double sum = 0.0;
  for (const BleedingSource& s : sources_) {
    if (s.state == BleedingSource::kOpen) m.sources_open++;
    if (s.state == BleedingSource::kOpen && s.vessel) m.vessels_open++;
    if (s.state == BleedingSource::kCoagulated) m.coagulated++;
    if (s.state == BleedingSource::kStopped) m.stopped++;
    if (s.controlled_s >= 0.0) {
      const double d = s.controlled_s - s.opened_s;
      sum += d;
      m.max_control_s = std::max(m.max_control_s, d);
      controlled++;
    }
  }
  m.mean_control_s = controlled > 0 ? sum / controlled : 0.0;
  return m;
}

std::string OperatingField::checksum() const {
  std::vector<uint8_t> b;
  const auto put = [&](const void* p, size_t n) {
    const auto* c = static_cast<const uint8_t*>(p);
    b.insert(b.end(), c, c + n);
  };
  for (const Pool& p : pools_) {
    put(&p.seed, sizeof p.seed);
    put(&p.blood, sizeof p.blood);
    put(&p.saline, sizeof p.saline);
  }
  for (const BleedingSource& s : sources_) {
    put(&s.voxel, sizeof s.voxel);
    put(&s.state, sizeof s.state);
    put(&s.flow_ml_s, sizeof s.flow_ml_s);
    put(&s.opened_s, sizeof s.opened_s);
    put(&s.controlled_s, sizeof s.controlled_s);
    put(&s.coag_s, sizeof s.coag_s);
  }
  for (const FieldVoxel& v : picture_) {
    put(&v.index, sizeof v.index);
    put(&v.fill, 3);
  }
  for (const WetVoxel& w : wet_) put(&w.fill, sizeof w.fill);
  const double figures[] = {m_.blood_loss_ml, m_.suctioned_ml, m_.runoff_ml, m_.rinse_ml, m_.tumour_hidden_s};
  put(figures, sizeof figures);
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08x", crc32Of(b.data(), b.size()));
  return hex;
}

}  // namespace microsim
