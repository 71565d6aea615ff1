#include "devices/sim_probe.h"

#include <algorithm>
#include <cmath>

#include "scene/config_reader.h"
#include "scene/error.h"

namespace microsim {
namespace {

uint32_t mix(uint64_t a, uint32_t seed) noexcept {
  uint64_t h = a * 0x9e3779b97f4a7c15ull ^ seed;
  h ^= h >> 31;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 29;
  return uint32_t(h);
}
double unit(uint64_t a, uint32_t seed) noexcept { return double(mix(a, seed)) / 4294967295.0; }

}  // namespace

double ProbeScript::duration_s() const noexcept {
  double t = 0.0;
  for (size_t i = 0; i < waypoints.size(); ++i) {
    if (i > 0) t += glm::length(waypoints[i].position_mm - waypoints[i - 1].position_mm) / waypoints[i].speed_mm_s;
    t += waypoints[i].dwell_s;
  }
  return t;
}

// The keys of a probe script (config/probe/*.json), its waypoints and its faults
// (ProbeScript).
constexpr std::string_view kScriptKeys[]{"waypoints", "loop", "max_force_n", "max_stiffness_n_per_mm", "faults", "hand"};
constexpr std::string_view kHandKeys[]{"mass_kg", "stiffness_n_per_mm", "damping_n_s_per_mm"};
constexpr std::string_view kWaypointKeys[]{"position_mm", "speed_mm_s", "dwell_s", "cut", "tool", "irrigate"};
constexpr std::string_view kFaultKeys[]{"latency_ticks", "jitter_mm", "drop_probability", "seed", "disconnects"};

ProbeScript ProbeScript::parse(std::string_view text, const std::string& source) {
  const cfg::Json j = cfg::parseObjectText(text, source);
  const cfg::Object top(j, source, "", kScriptKeys);
  ProbeScript s;
  const cfg::Json& wps = top.array("waypoints", 1, "a non-empty array");
  for (size_t i = 0; i < wps.size(); ++i) {
    const cfg::Object w = top.element("waypoints", i, kWaypointKeys);
    Waypoint p;
    p.position_mm = w.vec3("position_mm", -1e4, 1e4);
    p.speed_mm_s = w.number("speed_mm_s", 1e-3, 1e4, p.speed_mm_s);
    p.dwell_s = w.number("dwell_s", 0, 1e5, p.dwell_s);
    p.cut = w.flag("cut", p.cut);
    p.irrigate = w.flag("irrigate", p.irrigate);
    p.tool = int(w.integer("tool", 0, 7, p.tool));
    s.waypoints.push_back(p);
  }
  s.loop = top.flag("loop", s.loop);
  s.max_force_n = top.number("max_force_n", 0, 100, s.max_force_n);
  s.max_stiffness_n_per_mm = top.number("max_stiffness_n_per_mm", 0, 100, s.max_stiffness_n_per_mm);
  if (top.has("hand")) {
    const cfg::Object h = top.child("hand", kHandKeys);
    s.hand.on = true;
    s.hand.mass_kg = h.number("mass_kg", 0.01, 10, s.hand.mass_kg);
    s.hand.stiffness_n_per_mm = h.number("stiffness_n_per_mm", 0.01, 10, s.hand.stiffness_n_per_mm);
    s.hand.damping_n_s_per_mm = h.number("damping_n_s_per_mm", 0, 1, s.hand.damping_n_s_per_mm);
  }
  if (top.has("faults")) {
    const cfg::Object f = top.child("faults", kFaultKeys);
    s.latency_ticks = int(f.integer("latency_ticks", 0, 1000, s.latency_ticks));
    s.jitter_mm = f.number("jitter_mm", 0, 100, s.jitter_mm);
    s.drop_probability = f.number("drop_probability", 0, 1, s.drop_probability);
    s.seed = uint32_t(f.integer("seed", 0, 4294967295LL, s.seed));
    if (f.has("disconnects")) {
      const cfg::Json& d = f.array("disconnects", 0, "[[start_s, duration_s], ...]");
      for (size_t i = 0; i < d.size(); ++i) {
        const std::string fd = f.field("disconnects") + "[" + std::to_string(i) + "]";
        if (!d[i].is_array() || d[i].size() != 2) throw InputError(source, "field '" + fd + "': expected [start_s, duration_s]");
        for (size_t k = 0; k < 2; ++k)
          if (!d[i][k].is_number() || !(d[i][k].get<double>() >= 0.0 && d[i][k].get<double>() <= 1e6))
            throw InputError(source, "field '" + fd + "[" + std::to_string(k) + "]': expected a number in 0..1000000");
        s.disconnects.push_back({d[i][0].get<double>(), d[i][1].get<double>()});
      }
    }
  }
  return s;
}

ProbeScript ProbeScript::load(const std::string& path) { return parse(cfg::readTextFile(path, "probe script"), path); }

SimProbe::SimProbe(ProbeScript script) : script_(std::move(script)) {
  caps_.name = "simulated probe";
  caps_.max_force_n = script_.max_force_n;
  caps_.max_stiffness_n_per_mm = script_.max_stiffness_n_per_mm;
  glm::dvec3 lo(1e9), hi(-1e9);
  for (const auto& w : script_.waypoints) {
    lo = glm::min(lo, w.position_mm);
    hi = glm::max(hi, w.position_mm);
  }
  caps_.workspace_min_mm = lo;
  caps_.workspace_max_mm = hi;
}

void SimProbe::open() {
  if (script_.waypoints.empty() && !steer_) throw DeviceError("simulated probe: the script has no waypoints");
  arrive_s_.clear();
  leave_s_.clear();
  double t = 0.0;
  for (size_t i = 0; i < script_.waypoints.size(); ++i) {
    if (i > 0)
      t += glm::length(script_.waypoints[i].position_mm - script_.waypoints[i - 1].position_mm) / script_.waypoints[i].speed_mm_s;
    arrive_s_.push_back(t);
    t += script_.waypoints[i].dwell_s;
    leave_s_.push_back(t);
  }
  history_.assign(size_t(script_.latency_ticks) + 1, ProbeState{});
  hand_ns_ = -1;
  start_ns_ = -1;
  reads_ = 0;
}

ProbeState SimProbe::scripted(double t) const noexcept {
  ProbeState s;
  const auto& w = script_.waypoints;
  const double total = leave_s_.back();
  if (script_.loop && total > 0.0) t = std::fmod(t, total);
  // Waypoints are few: a linear scan is bounded by the script's length.
  size_t i = 0;
  while (i + 1 < w.size() && t >= leave_s_[i]) ++i;
  if (t >= arrive_s_[i] || i == 0) {
    s.position_mm = w[i].position_mm;  // dwelling (or before the first move)
  } else {
    const double seg = arrive_s_[i] - leave_s_[i - 1];
    const double f = seg > 0 ? (t - leave_s_[i - 1]) / seg : 1.0;
    s.position_mm = glm::mix(w[i - 1].position_mm, w[i].position_mm, std::clamp(f, 0.0, 1.0));
    s.velocity_mm_s = (w[i].position_mm - w[i - 1].position_mm) / std::max(seg, 1e-9);
  }
  s.buttons = (w[i].cut ? uint32_t(kButtonCut) : 0u) | (w[i].irrigate ? uint32_t(kButtonIrrigate) : 0u);
  return s;
}

int SimProbe::scriptedTool(int64_t now_ns) const noexcept {
  if (start_ns_ < 0 || arrive_s_.empty()) return -1;
  double t = double(now_ns - start_ns_) * 1e-9;
  const double total = leave_s_.back();
  if (script_.loop && total > 0.0) t = std::fmod(t, total);
  size_t i = 0;
  while (i + 1 < script_.waypoints.size() && t >= leave_s_[i]) ++i;
  for (size_t k = i + 1; k-- > 0;)
    if (script_.waypoints[k].tool >= 0) return script_.waypoints[k].tool;
  return -1;
}

bool SimProbe::finished(int64_t now_ns) const noexcept {
  return !script_.loop && start_ns_ >= 0 && !leave_s_.empty() && double(now_ns - start_ns_) * 1e-9 > leave_s_.back();
}

IoStatus SimProbe::read(ProbeState& out, int64_t now_ns) noexcept {
  if (start_ns_ < 0) start_ns_ = now_ns;
  const uint64_t n = reads_++;
  const double t = double(now_ns - start_ns_) * 1e-9;
  for (const auto& [at, dur] : script_.disconnects)
    if (t >= at && t < at + dur) return IoStatus::kDisconnected;
  if (script_.drop_probability > 0.0 && unit(n, script_.seed) < script_.drop_probability) return IoStatus::kNoData;
  ProbeState s;
  if (steer_) {
    (void)steer_->read(steered_);
    s.position_mm = steered_.position_mm;
    s.velocity_mm_s = steered_.velocity_mm_s;
    s.buttons = steered_.buttons;
  } else {
    s = scripted(t);
  }
  if (script_.hand.on || steer_) followHand(s, now_ns);
  if (script_.jitter_mm > 0.0)
    for (int a = 0; a < 3; ++a) s.position_mm[a] += (unit(n * 3 + uint64_t(a), script_.seed ^ 0x5bd1e995u) - 0.5) * 2.0 * script_.jitter_mm;
  // Latency: report the state from latency_ticks reads ago.
  history_[n % history_.size()] = s;
  out = history_[(n + 1) % history_.size()];
  if (n < history_.size() - 1) out = history_[0];
  out.sequence = ++sequence_;
  return IoStatus::kOk;
}

void SimProbe::followHand(ProbeState& s, int64_t now_ns) noexcept {
  if (hand_ns_ < 0) {
    hand_mm_ = s.position_mm;
    hand_mm_s_ = s.velocity_mm_s;
  } else {
    // Semi-implicit Euler in 0.1 ms sub-steps, the force last written held over the
    // whole span (the device's zero-order hold): finer than the loop, so a wall
    // rendered at 1 kHz feels its sampling as a real handle does.
    const double span = std::min(double(now_ns - hand_ns_) * 1e-9, 0.05);
    const int n = std::max(1, int(std::ceil(span / 1e-4)));
    const double dt = span / n;
    const ProbeScript::Hand& h = script_.hand;
    const double k = steer_ ? steered_.grip_n_per_mm : h.stiffness_n_per_mm;
    const double b = steer_ ? steered_.damping_n_s_per_mm : h.damping_n_s_per_mm;
    const glm::dvec3 load = steer_ ? steered_.load_n : glm::dvec3(0.0);
    for (int i = 0; i < n; ++i) {
      const glm::dvec3 f = k * (s.position_mm - hand_mm_) + b * (s.velocity_mm_s - hand_mm_s_) + last_force_ + load;
      hand_mm_s_ += f / h.mass_kg * 1000.0 * dt;  // N/kg = m/s^2 = 1000 mm/s^2
      hand_mm_ += hand_mm_s_ * dt;
    }
  }
  hand_ns_ = now_ns;
  s.position_mm = hand_mm_;
  s.velocity_mm_s = hand_mm_s_;
}

IoStatus SimProbe::write(const ProbeCommand& cmd) noexcept {
  last_force_ = clampForce(cmd.force_n, caps_.max_force_n);
  return IoStatus::kOk;
}

void SimProbe::setSafe() noexcept { last_force_ = glm::dvec3(0.0); }

}  // namespace microsim
