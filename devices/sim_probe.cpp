#include "devices/sim_probe.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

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

ProbeScript ProbeScript::parse(std::string_view text, const std::string& source) {
  using nlohmann::json;
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(source, "not a JSON object");
  ProbeScript s;
  auto num = [&](const json& v, const std::string& f, double lo, double hi) {
    if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi))
      throw InputError(source, "field '" + f + "': expected a number in " + std::to_string(lo) + ".." + std::to_string(hi));
    return v.get<double>();
  };
  if (!j.contains("waypoints") || !j["waypoints"].is_array() || j["waypoints"].empty())
    throw InputError(source, "field 'waypoints': expected a non-empty array");
  for (size_t i = 0; i < j["waypoints"].size(); ++i) {
    const json& w = j["waypoints"][i];
    const std::string f = "waypoints[" + std::to_string(i) + "]";
    if (!w.is_object() || !w.contains("position_mm") || !w["position_mm"].is_array() || w["position_mm"].size() != 3)
      throw InputError(source, "field '" + f + ".position_mm': expected [x, y, z]");
    Waypoint p;
    for (int a = 0; a < 3; ++a) p.position_mm[a] = num(w["position_mm"][size_t(a)], f + ".position_mm", -1e4, 1e4);
    if (w.contains("speed_mm_s")) p.speed_mm_s = num(w["speed_mm_s"], f + ".speed_mm_s", 1e-3, 1e4);
    if (w.contains("dwell_s")) p.dwell_s = num(w["dwell_s"], f + ".dwell_s", 0, 1e5);
    if (w.contains("cut")) {
      if (!w["cut"].is_boolean()) throw InputError(source, "field '" + f + ".cut': expected true or false");
      p.cut = w["cut"].get<bool>();
    }
    s.waypoints.push_back(p);
  }
  if (j.contains("loop")) {
    if (!j["loop"].is_boolean()) throw InputError(source, "field 'loop': expected true or false");
    s.loop = j["loop"].get<bool>();
  }
  if (j.contains("max_force_n")) s.max_force_n = num(j["max_force_n"], "max_force_n", 0, 100);
  if (j.contains("max_stiffness_n_per_mm")) s.max_stiffness_n_per_mm = num(j["max_stiffness_n_per_mm"], "max_stiffness_n_per_mm", 0, 100);
  if (j.contains("faults")) {
    const json& f = j["faults"];
    if (!f.is_object()) throw InputError(source, "field 'faults': expected an object");
    if (f.contains("latency_ticks")) s.latency_ticks = int(num(f["latency_ticks"], "faults.latency_ticks", 0, 1000));
    if (f.contains("jitter_mm")) s.jitter_mm = num(f["jitter_mm"], "faults.jitter_mm", 0, 100);
    if (f.contains("drop_probability")) s.drop_probability = num(f["drop_probability"], "faults.drop_probability", 0, 1);
    if (f.contains("seed")) s.seed = uint32_t(num(f["seed"], "faults.seed", 0, 4294967295.0));
    if (f.contains("disconnects")) {
      if (!f["disconnects"].is_array()) throw InputError(source, "field 'faults.disconnects': expected [[start_s, duration_s], ...]");
      for (size_t i = 0; i < f["disconnects"].size(); ++i) {
        const json& d = f["disconnects"][i];
        const std::string fd = "faults.disconnects[" + std::to_string(i) + "]";
        if (!d.is_array() || d.size() != 2) throw InputError(source, "field '" + fd + "': expected [start_s, duration_s]");
        s.disconnects.push_back({num(d[0], fd + "[0]", 0, 1e6), num(d[1], fd + "[1]", 0, 1e6)});
      }
    }
  }
  return s;
}

ProbeScript ProbeScript::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open probe script");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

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
  if (script_.waypoints.empty()) throw DeviceError("simulated probe: the script has no waypoints");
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
  s.buttons = w[i].cut ? uint32_t(kButtonCut) : 0u;
  return s;
}

bool SimProbe::finished(int64_t now_ns) const noexcept {
  return !script_.loop && start_ns_ >= 0 && double(now_ns - start_ns_) * 1e-9 > leave_s_.back();
}

IoStatus SimProbe::read(ProbeState& out, int64_t now_ns) noexcept {
  if (start_ns_ < 0) start_ns_ = now_ns;
  const uint64_t n = reads_++;
  const double t = double(now_ns - start_ns_) * 1e-9;
  for (const auto& [at, dur] : script_.disconnects)
    if (t >= at && t < at + dur) return IoStatus::kDisconnected;
  if (script_.drop_probability > 0.0 && unit(n, script_.seed) < script_.drop_probability) return IoStatus::kNoData;
  ProbeState s = scripted(t);
  if (script_.jitter_mm > 0.0)
    for (int a = 0; a < 3; ++a) s.position_mm[a] += (unit(n * 3 + uint64_t(a), script_.seed ^ 0x5bd1e995u) - 0.5) * 2.0 * script_.jitter_mm;
  // Latency: report the state from latency_ticks reads ago.
  history_[n % history_.size()] = s;
  out = history_[(n + 1) % history_.size()];
  if (n < history_.size() - 1) out = history_[0];
  out.sequence = ++sequence_;
  return IoStatus::kOk;
}

IoStatus SimProbe::write(const ProbeCommand& cmd) noexcept {
  last_force_ = clampForce(cmd.force_n, caps_.max_force_n);
  return IoStatus::kOk;
}

void SimProbe::setSafe() noexcept { last_force_ = glm::dvec3(0.0); }

}  // namespace microsim
