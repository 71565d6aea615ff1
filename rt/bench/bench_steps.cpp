#include "rt/bench/bench_steps.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace microsim::bench {

namespace {

constexpr double kFirmGrip = 0.5;    // [N/mm] a hand holding the handle to move it
constexpr double kLightGrip = 0.1;   // [N/mm] held lightly, so a force moves it
constexpr double kG = 9.81;          // [m/s^2]
constexpr double kScaleTolerance = 0.15;  // a ratio within 15 % of 1 passes
constexpr int kWallAxis = 2;         // the wall's normal: z
constexpr double kWallPressMm = 3.0; // the hand's target past the wall

std::string fmt(const char* f, double a) {
  char b[160];
  std::snprintf(b, sizeof b, f, a);
  return b;
}
std::string fmt(const char* f, double a, double b2) {
  char b[200];
  std::snprintf(b, sizeof b, f, a, b2);
  return b;
}
std::string fmt(const char* f, double a, double b2, double c) {
  char b[240];
  std::snprintf(b, sizeof b, f, a, b2, c);
  return b;
}

std::string axisSigned(const glm::dvec3& v) {
  for (int a = 0; a < 3; ++a)
    if (v[a] != 0.0) return std::string(v[a] > 0 ? "+" : "-") + axisName(a);
  return "?";
}

// The mean position over a phase's samples from `from` (a fraction of it) to its end,
// leaving out the ticks a fault zeroed the force on and the 100 ms after each (the
// handle moved without the force it was meant to feel).
glm::dvec3 meanOf(const StepRun& r, size_t phase, double from) {
  constexpr int64_t kAfterFaultNs = 100'000'000;
  std::vector<const Sample*> in;
  int64_t fault_ns = INT64_MIN / 2;
  for (const Sample& s : r.samples) {
    const bool fault = s.status == IoStatus::kDisconnected || s.status == IoStatus::kTimeout || s.status == IoStatus::kDeviceFault;
    if (fault) fault_ns = s.now_ns;
    if (s.phase == phase && s.status == IoStatus::kOk && s.now_ns - fault_ns > kAfterFaultNs) in.push_back(&s);
  }
  if (in.empty())
    for (const Sample& s : r.samples)
      if (s.phase == phase) in.push_back(&s);
  if (in.empty()) return glm::dvec3(0.0);
  const size_t first = std::min(in.size() - 1, size_t(double(in.size()) * from));
  glm::dvec3 m(0.0);
  for (size_t i = first; i < in.size(); ++i) m += in[i]->position_mm;
  return m / double(in.size() - first);
}

glm::dvec3 medianOf(std::vector<glm::dvec3> v) {
  if (v.empty()) return glm::dvec3(0.0);
  glm::dvec3 m;
  for (int a = 0; a < 3; ++a) {
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end(),
                     [a](const glm::dvec3& x, const glm::dvec3& y) { return x[a] < y[a]; });
    m[a] = v[v.size() / 2][a];
  }
  return m;
}

// Where the handle was held out over phases [first, end) of a step: the longest time
// it stayed still (within 1 mm) away from `base` (by at least `away_mm`), as the median
// of those reports. A person, or a recording of one, moves when the prompt says and not
// on the bench's clock, so the hold is found wherever in the window it fell; a move
// into or out of the window (the previous axis coming back, the next step's sweep
// starting) never holds still, and is left out. `base` when it never held still away.
glm::dvec3 heldOut(const StepRun& r, size_t first, size_t end, const glm::dvec3& base, double away_mm) {
  constexpr double kStillMm = 1.0;
  std::vector<const Sample*> in;
  for (const Sample& s : r.samples)
    if (s.fresh && s.phase >= first && s.phase < end) in.push_back(&s);
  size_t best_from = 0, best_to = 0;
  int64_t best_ns = 0;
  for (size_t i = 0; i < in.size();) {
    size_t j = i + 1;
    while (j < in.size() && glm::length(in[j]->position_mm - in[i]->position_mm) < kStillMm) ++j;
    const int64_t held_ns = in[j - 1]->now_ns - in[i]->now_ns;
    if (glm::length(in[i]->position_mm - base) >= away_mm && held_ns > best_ns) {
      best_ns = held_ns;
      best_from = i;
      best_to = j;
    }
    i = j;
  }
  if (best_to == 0) return base;
  std::vector<glm::dvec3> held;
  for (size_t k = best_from; k < best_to; ++k) held.push_back(in[k]->position_mm);
  return medianOf(std::move(held));
}

int dominant(const glm::dvec3& d) {
  int j = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(d[a]) > std::abs(d[j])) j = a;
  return j;
}

nlohmann::ordered_json vec(const glm::dvec3& v) {
  const auto r = [](double x) { return std::round(x * 1000.0) / 1000.0; };
  return nlohmann::ordered_json::array({r(v.x), r(v.y), r(v.z)});
}

double percentileOf(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

void countFaults(const StepRun& r, StepResult& out, BenchContext& c) {
  size_t ticks[kIoStatusCount] = {}, episodes[kIoStatusCount] = {};
  IoStatus prev = IoStatus::kOk;
  for (const Sample& s : r.samples) {
    ticks[size_t(s.status)]++;
    if (s.status != prev) episodes[size_t(s.status)]++;
    prev = s.status;
  }
  const size_t n = std::max<size_t>(1, r.samples.size());
  for (IoStatus st : {IoStatus::kDisconnected, IoStatus::kTimeout, IoStatus::kDeviceFault}) {
    const size_t k = ticks[size_t(st)];
    if (k == 0) continue;
    const std::string line = std::string("the device reported ") + ioStatusName(st) + " on " + std::to_string(k) + " of " +
                             std::to_string(n) + " ticks, " + std::to_string(episodes[size_t(st)]) +
                             (episodes[size_t(st)] == 1 ? " time" : " times") + "; the force was zeroed each time";
    // A timeout now and then (a late report: on a loaded machine, a stall of the host)
    // is told, not failed: the probe went safe and came back. A disconnect, a fault of
    // the device's own, or timeouts more than five times or over 5 % of the step fail it.
    if (st == IoStatus::kTimeout && k * 20 <= n && episodes[size_t(st)] <= 5) {
      out.notes.push_back(line);
    } else {
      c.faulted = true;
      out.failures.push_back(line);
    }
  }
}

HandAction hold(glm::dvec3 at, double grip) {
  HandAction h;
  h.kind = HandAction::kHold;
  h.to_mm = at;
  h.grip_n_per_mm = grip;
  return h;
}

// A spring or a wall needs force, and a force that pushes the way it is meant to (the
// wrong way, it pushes the handle away and it runs off).
bool springsPossible(const BenchContext& c, std::string& why) {
  if (!c.caps.has_force()) {
    why = "the device renders no force";
    return false;
  }
  if (c.force_direction_checked && !c.force_direction_ok) {
    why = "the force direction is wrong: fix it first";
    return false;
  }
  return true;
}

}  // namespace

std::vector<double> stiffnessLadder(const BenchContext& c) {
  std::vector<double> out;
  const double top = std::min(10.0, std::max(2.0 * c.caps.max_stiffness_n_per_mm, 0.5));
  for (double k = c.settings.ladder_start_n_per_mm; k <= top * 1.0001 && out.size() < 64; k *= c.settings.ladder_ratio) out.push_back(k);
  return out;
}

std::string stepPrompt(const std::string& step, const BenchContext& c) {
  const BenchSettings& s = c.settings;
  if (step == "reports") return "Reports: hold the handle still, and press each of its buttons once.";
  if (step == "axes")
    return fmt("Axes: for each of +x, +y, +z in turn, when asked: move the handle %.0f mm along it (a ruler), "
               "hold it there, and bring it back.",
               s.travel_mm);
  if (step == "workspace") return "Workspace: sweep the handle out to each of its limits (left, right, down, up, in, out) and back.";
  if (step == "force_direction")
    return fmt("Force direction: hold the handle lightly, fingertips only. It is pushed %.1f N along +x, +y, +z in turn.", s.force_n);
  if (step == "force_scale")
    return fmt("Force scale: let go of the handle; a spring holds it. When asked, hang the %.0f g mass on it, and let go again.",
               s.mass_kg * 1000.0);
  if (step == "stability") return "Stability: hold the handle lightly against the virtual wall (push towards -z); its stiffness rises step by step.";
  return step;
}

std::vector<Phase> planStep(const std::string& step, const BenchContext& c, std::string& why) {
  const BenchSettings& s = c.settings;
  const glm::dvec3 centre = c.centre_mm;
  std::vector<Phase> out;
  const bool force = c.caps.has_force();
  if (step == "reports") {
    Phase p;
    p.seconds = s.reports_s;
    p.hand = hold(centre, kFirmGrip);
    p.hand.press_buttons = kButtonCut | kButtonClutch;
    out.push_back(p);
  } else if (step == "axes") {
    const double q = s.axis_s / 4.0;
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 to = centre;
      to[a] += s.travel_mm;
      Phase rest, move, there, back;
      rest.seconds = move.seconds = there.seconds = back.seconds = q;
      rest.hand = hold(centre, kFirmGrip);
      move.hand = hold(to, kFirmGrip);
      move.hand.kind = HandAction::kMove;
      move.hand.from_mm = centre;
      there.hand = hold(to, kFirmGrip);
      back.hand = move.hand;
      back.hand.from_mm = to;
      back.hand.to_mm = centre;
      out.insert(out.end(), {rest, move, there, back});
    }
  } else if (step == "workspace") {
    Phase p;
    p.seconds = s.workspace_s;
    p.hand.kind = HandAction::kSweep;
    p.hand.grip_n_per_mm = kFirmGrip;
    if (c.hand) c.hand->limits(p.hand.box_min_mm, p.hand.box_max_mm);
    out.push_back(p);
  } else if (step == "force_direction") {
    if (!force) {
      why = "the device renders no force";
      return {};
    }
    const double q = s.force_axis_s / 5.0;
    for (int a = 0; a < 3; ++a) {
      Phase rest, push, release;
      rest.seconds = q;
      push.seconds = 2.0 * q;
      release.seconds = 2.0 * q;
      rest.hand = push.hand = release.hand = hold(centre, kLightGrip);
      push.law.kind = ForceLaw::kConstant;
      push.law.force_n[a] = std::min(s.force_n, std::min(s.max_force_n, c.caps.max_force_n));
      out.insert(out.end(), {rest, push, release});
    }
  } else if (step == "force_scale") {
    if (!springsPossible(c, why)) return {};
    Phase tare, load;
    tare.seconds = 0.4 * s.force_scale_s;
    load.seconds = 0.6 * s.force_scale_s;
    tare.law.kind = load.law.kind = ForceLaw::kSpring;
    tare.law.centre_mm = load.law.centre_mm = centre;
    tare.law.k_n_per_mm = load.law.k_n_per_mm = s.spring_n_per_mm;
    // Critically damped for a 0.2 kg handle, so the hung mass settles within the phase.
    tare.law.damping_n_s_per_mm = load.law.damping_n_s_per_mm = 2.0 * std::sqrt(s.spring_n_per_mm * 1000.0 * 0.2) / 1000.0;
    tare.hand = hold(centre, 0.0);
    tare.hand.kind = HandAction::kLetGo;
    load.hand = tare.hand;
    load.hand.load_n = s.gravity * (s.mass_kg * kG);
    out.insert(out.end(), {tare, load});
  } else if (step == "stability") {
    if (!springsPossible(c, why)) return {};
    glm::dvec3 press = centre;
    press[kWallAxis] -= kWallPressMm;
    const std::vector<double> ladder = stiffnessLadder(c);
    // The hand comes to the wall at its first stiffness and settles there, unjudged.
    Phase settle;
    settle.seconds = 1.0;
    settle.law.kind = ForceLaw::kWall;
    settle.law.centre_mm = centre;
    settle.law.k_n_per_mm = ladder.empty() ? 0.0 : ladder.front();
    settle.law.axis = kWallAxis;
    settle.law.side = -1.0;
    settle.hand = hold(press, kLightGrip);
    out.push_back(settle);
    for (double k : ladder) {
      Phase p;
      p.seconds = s.rung_s;
      p.law.kind = ForceLaw::kWall;
      p.law.centre_mm = centre;
      p.law.k_n_per_mm = k;
      p.law.axis = kWallAxis;
      p.law.side = -1.0;
      p.hand = hold(press, kLightGrip);
      p.law.tap_n = 0.3;
      p.law.tap_s = 0.005;
      p.stop_if_oscillating = true;
      out.push_back(p);
    }
  }
  return out;
}

StepResult analyseStep(const std::string& step, const StepRun& r, BenchContext& c) {
  StepResult out;
  out.name = step;
  countFaults(r, out, c);
  const BenchSettings& s = c.settings;
  if (r.interrupted) out.failures.push_back("interrupted");
  // What the step itself found, apart from the device's faults and an interruption.
  const size_t before = out.failures.size();
  const auto ownFindingsOk = [&] { return out.failures.size() == before; };
  if (step == "reports") {
    std::vector<double> gaps;
    int64_t last = -1;
    size_t fresh = 0, malformed = 0;
    uint32_t buttons = 0;
    for (const Sample& x : r.samples) {
      if (x.status == IoStatus::kMalformed) ++malformed;
      if (!x.fresh) continue;
      ++fresh;
      buttons |= x.buttons;
      if (last >= 0) gaps.push_back(double(x.now_ns - last) * 1e-6);
      last = x.now_ns;
    }
    const double rate = double(fresh) / s.reports_s;
    const double p50 = percentileOf(gaps, 0.5), p99 = percentileOf(gaps, 0.99);
    std::vector<glm::dvec3> still;
    for (const Sample& x : r.samples)
      if (x.fresh) still.push_back(x.position_mm);
    if (!still.empty()) {
      c.rest_known = true;
      c.rest_mm = medianOf(std::move(still));
      out.figures["rest_mm"] = vec(c.rest_mm);
    }
    out.figures["reports"] = fresh;
    out.figures["rate_hz"] = std::round(rate * 10.0) / 10.0;
    out.figures["interval_p50_ms"] = std::round(p50 * 1000.0) / 1000.0;
    out.figures["interval_p99_ms"] = std::round(p99 * 1000.0) / 1000.0;
    out.figures["malformed"] = malformed;
    std::vector<std::string> names;
    if (buttons & kButtonCut) names.push_back("cut");
    if (buttons & kButtonClutch) names.push_back("clutch");
    if (buttons & kButtonIrrigate) names.push_back("irrigate");
    out.figures["buttons"] = names;
    out.notes.push_back(fmt("%.0f reports a second, interval p50 %.2f ms, p99 %.2f ms", rate, p50, p99) + "; " +
                        std::to_string(malformed) + " malformed");
    std::string b = names.empty() ? "no button pressed" : "buttons pressed:";
    for (const std::string& n : names) b += " " + n;
    out.notes.push_back(b);
    if (c.backend == "mouse") out.notes.push_back("the mouse is read every tick: its moves arrive with the window's events");
    if (fresh == 0) out.failures.push_back(fmt("no report in %.1f s: is the device sending?", s.reports_s));
    if (malformed * 100 > fresh + malformed && malformed > 0)
      out.failures.push_back(std::to_string(malformed) + " ticks read a malformed report, against " + std::to_string(fresh) +
                             " good ones: " +
                             (c.backend == "hid" ? "the report layout (offsets, lengths, ids) does not match the device"
                                                 : "packets failed their checks (length, CRC, sequence): the cable, or the firmware"));
  } else if (step == "axes") {
    c.axes_checked = true;
    nlohmann::ordered_json axes = nlohmann::ordered_json::object();
    // The rest: as the reports step found it, else the first fifth of this step.
    glm::dvec3 base = c.rest_mm;
    if (!c.rest_known) {
      std::vector<glm::dvec3> first;
      for (const Sample& x : r.samples)
        if (x.fresh && x.t_s < 0.2f * float(s.axis_s)) first.push_back(x.position_mm);
      base = medianOf(std::move(first));
    }
    for (int a = 0; a < 3; ++a) {
      const glm::dvec3 d = heldOut(r, size_t(4 * a), size_t(4 * a + 4), base, 0.2 * s.travel_mm) - base;
      const int j = dominant(d);
      const double ratio = std::abs(d[j]) / s.travel_mm;
      axes[axisName(a)] = {{"moved_mm", vec(d)}, {"ratio", std::round(ratio * 1000.0) / 1000.0}};
      const std::string name = axisName(a);
      if (std::abs(d[j]) < 0.2 * s.travel_mm) {
        out.failures.push_back("axis " + name + ": moving " + fmt("%.0f mm", s.travel_mm) + " along +" + name + " moved the report " +
                               fmt("%.1f mm", glm::length(d)) + ": is the axis in the report layout?");
        continue;
      }
      if (j != a) {
        c.swapped = true;
        out.failures.push_back("axis " + name + ": moving along +" + name + " showed on " + axisName(j) + " (" +
                               fmt("%+.1f mm", d[j]) + "): " + name + " and " + axisName(j) +
                               " are swapped in the config's report layout");
        continue;
      }
      if (d[a] < 0.0) {
        c.axis_sign[a] = -1.0;
        out.failures.push_back("axis " + name + " is inverted: moving " + fmt("%.0f mm", s.travel_mm) + " along +" + name +
                               " moved the report " + fmt("%+.1f mm", d[a]));
      }
      if (!c.rate_mode && std::abs(ratio - 1.0) > kScaleTolerance) {
        c.axis_scale[a] = 1.0 / ratio;
        out.failures.push_back("axis " + name + " scale: " + fmt("%.1f mm reported for %.0f mm moved (%.2fx", std::abs(d[a]), s.travel_mm, ratio) +
                               "): the config's scale for " + name + " should be " + fmt("%.3g times what it is", 1.0 / ratio));
      }
      out.notes.push_back("+" + name + ": " + fmt("%+.1f mm reported for %.0f mm moved", d[a], s.travel_mm));
    }
    out.figures["axes"] = axes;
    c.axes_ok = ownFindingsOk();
  } else if (step == "workspace") {
    glm::dvec3 lo(1e300), hi(-1e300);
    size_t n = 0;
    for (const Sample& x : r.samples)
      if (x.fresh) {
        lo = glm::min(lo, x.position_mm);
        hi = glm::max(hi, x.position_mm);
        ++n;
      }
    if (n == 0) {
      out.failures.push_back("no report during the sweep");
    } else {
      const glm::dvec3 size = hi - lo, conf = c.caps.workspace_max_mm - c.caps.workspace_min_mm;
      out.figures["min_mm"] = vec(lo);
      out.figures["max_mm"] = vec(hi);
      out.figures["centre_mm"] = vec(0.5 * (lo + hi));
      out.figures["size_mm"] = vec(size);
      out.notes.push_back("box " + fmt("%.1f x %.1f x %.1f mm", size.x, size.y, size.z) + " centred at " +
                          fmt("(%.1f, %.1f, %.1f) mm", 0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), 0.5 * (lo.z + hi.z)));
      bool swept = true;
      for (int a = 0; a < 3; ++a) {
        if (size[a] < 0.2 * conf[a]) {
          swept = false;
          out.failures.push_back(std::string("the sweep covered ") + fmt("%.1f mm", size[a]) + " along " + axisName(a) + " of the config's " +
                                 fmt("%.0f mm", conf[a]) + ": sweep the handle to each limit");
        }
        if (lo[a] < c.caps.workspace_min_mm[a] - 5.0 || hi[a] > c.caps.workspace_max_mm[a] + 5.0)
          out.notes.push_back(std::string("along ") + axisName(a) + " the handle reached " + fmt("%.1f..%.1f mm", lo[a], hi[a]) +
                              ", beyond the config's " + fmt("%.1f..%.1f mm", c.caps.workspace_min_mm[a], c.caps.workspace_max_mm[a]));
      }
      if (swept) {
        c.workspace_measured = true;
        c.workspace_min_mm = lo;
        c.workspace_max_mm = hi;
        c.centre_mm = 0.5 * (lo + hi);
      }
    }
  } else if (step == "force_direction") {
    c.force_direction_checked = true;
    nlohmann::ordered_json axes = nlohmann::ordered_json::object();
    for (int a = 0; a < 3; ++a) {
      const glm::dvec3 p0 = meanOf(r, size_t(3 * a), 0.4), p1 = meanOf(r, size_t(3 * a + 1), 0.6);
      const glm::dvec3 d = p1 - p0;
      const int j = dominant(d);
      const std::string name = axisName(a);
      axes[name] = {{"moved_mm", vec(d)}};
      if (glm::length(d) < 0.3) {
        out.failures.push_back("force " + name + ": " + fmt("%.1f N along +", s.force_n) + name + " moved the handle " +
                               fmt("%.2f mm", glm::length(d)) + ": hold it more lightly, or the force does not reach the motors");
        continue;
      }
      if (j != a) {
        out.failures.push_back("force " + name + ": a push along +" + name + " moved the handle along " + axisName(j) + " (" +
                               fmt("%+.1f mm", d[j]) + "): the force axes are swapped");
        continue;
      }
      if (d[a] < 0.0) {
        // The correction is the sign seen in the config's frame, whatever its cause: a
        // motor wired backwards, or (when the axes step found this axis inverted) an
        // encoder read backwards with the force right.
        c.force_sign[a] = -1.0;
        out.failures.push_back("force " + name + " is inverted in the config's frame: " + fmt("%.1f N along +", s.force_n) + name +
                               " moved the handle " + fmt("%+.1f mm", d[a]) + " as reported" +
                               (c.axis_sign[a] < 0.0 ? std::string(" (the axes step found ") + name +
                                                           " inverted: the written config flips the reading and keeps the force)"
                                                     : std::string()));
        continue;
      }
      out.notes.push_back(fmt("%.1f N along +", s.force_n) + name + " moved the handle " + fmt("%+.1f mm", d[a]));
    }
    out.figures["axes"] = axes;
    c.force_direction_ok = ownFindingsOk() && !r.interrupted;
  } else if (step == "force_scale") {
    // At the cap the spring is no longer linear: the estimate would be wrong.
    const double cap = std::min(s.max_force_n, c.caps.max_force_n);
    size_t at_cap = 0;
    for (const Sample& x : r.samples)
      if (x.t_s > 0.0f && glm::length(x.force_n) >= 0.99 * cap) ++at_cap;
    if (at_cap > r.samples.size() / 20) {
      out.failures.push_back(fmt("the spring's force reached the %.1f N cap on %.0f %% of the ticks: the device renders too little "
                                 "to hold the handle and the mass (raise --max-force, or use a lighter mass)",
                                 cap, 100.0 * double(at_cap) / double(r.samples.size())));
      out.outcome = StepResult::kFailed;
      return out;
    }
    const glm::dvec3 tare = meanOf(r, 0, 0.6), load = meanOf(r, 1, 0.6);
    const double delta = glm::dot(load - tare, s.gravity);
    const double weight = s.mass_kg * kG;
    out.figures["deflection_mm"] = std::round(delta * 1000.0) / 1000.0;
    if (delta < 0.3) {
      out.failures.push_back(fmt("the %.0f g mass moved the handle %.2f mm along ", s.mass_kg * 1000.0, delta) + axisSigned(s.gravity) +
                             ": did it hang free, and is gravity that way?");
    } else {
      const double k_eff = weight / delta, ratio = k_eff / s.spring_n_per_mm;
      c.force_ratio = ratio;
      out.figures["effective_stiffness_n_per_mm"] = std::round(k_eff * 1000.0) / 1000.0;
      out.figures["force_ratio"] = std::round(ratio * 1000.0) / 1000.0;
      out.notes.push_back(fmt("the %.0f g mass moved the handle %.2f mm", s.mass_kg * 1000.0, delta) + ": the " +
                          fmt("%.2f N/mm spring renders as %.3f N/mm (%.2fx)", s.spring_n_per_mm, k_eff, ratio));
      if (std::abs(ratio - 1.0) > kScaleTolerance) {
        std::string fix = fmt("multiply the force scale by %.3g", 1.0 / ratio);
        if (c.backend == "falcon" && c.newton_mm_per_count != 0.0)
          fix = fmt("geometry.newton_mm_per_count %.4g should be %.4g", c.newton_mm_per_count, c.newton_mm_per_count * ratio);
        out.failures.push_back(fmt("force scale: the device renders %.2fx the force commanded: ", ratio) + fix);
      }
    }
  } else if (step == "stability") {
    const std::vector<double> ladder = stiffnessLadder(c);
    double stable = 0.0;
    // Phase 0 settles at the first rung's stiffness; the rungs follow.
    const size_t ran = r.stopped_at_phase >= 0 ? size_t(r.stopped_at_phase) : r.phases.size();
    if (ran > 1) stable = r.phases[ran - 1].law.k_n_per_mm;
    c.stability_measured = !r.interrupted;
    c.stable_k_n_per_mm = stable;
    out.figures["stable_stiffness_n_per_mm"] = std::round(stable * 1000.0) / 1000.0;
    out.figures["oscillated_at_n_per_mm"] =
        r.stopped_at_phase >= 0 ? nlohmann::ordered_json(std::round(r.phases[size_t(r.stopped_at_phase)].law.k_n_per_mm * 1000.0) / 1000.0)
                                : nlohmann::ordered_json(nullptr);
    if (r.stopped_at_phase < 0)
      out.notes.push_back(fmt("the wall stayed stable up to the ladder's top, %.2f N/mm", stable));
    else
      out.notes.push_back(fmt("the wall oscillated at %.2f N/mm; stable up to %.2f N/mm", r.phases[size_t(r.stopped_at_phase)].law.k_n_per_mm, stable));
    out.figures["rerun_rungs"] = r.rerun_rungs;
    if (r.rerun_rungs > 0)
      out.notes.push_back(fmt("%d rung(s) oscillated after the host stalled the loop or the device's readings by over 4 ms, and were run again",
                              r.rerun_rungs));
    out.figures["confirmed_rungs"] = r.confirmed_rungs;
    if (r.confirmed_rungs > 0)
      out.notes.push_back(fmt("%d rung(s) oscillated and were run once more to confirm it", r.confirmed_rungs));
    if (stable <= 0.0)
      out.failures.push_back(fmt("the wall oscillated even at %.2f N/mm", ladder.empty() ? 0.0 : ladder.front()));
    else if (c.caps.max_stiffness_n_per_mm > stable * 1.0001)
      out.failures.push_back(fmt("max_stiffness_n_per_mm %.2f is above the stable %.2f N/mm: tissue that stiff would oscillate "
                                 "(--write-config bounds it)",
                                 c.caps.max_stiffness_n_per_mm, stable));
  }
  out.outcome = out.failures.empty() ? StepResult::kPassed : StepResult::kFailed;
  return out;
}

}  // namespace microsim::bench
