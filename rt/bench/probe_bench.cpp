#include "rt/bench/probe_bench.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "devices/hid_map.h"
#include "devices/usb_config.h"
#include "scene/config_reader.h"
#include "scene/error.h"

namespace microsim::bench {

namespace fs = std::filesystem;

bool BenchReport::passed() const noexcept {
  if (interrupted || steps.empty()) return false;
  for (const StepResult& s : steps)
    if (s.outcome == StepResult::kFailed) return false;
  return true;
}

BenchReport runBench(Probe& probe, Integrator* hand, BenchContext& c, const BenchIo& io, const std::atomic<bool>& stop,
                     ClockSource& clock, bool realtime) {
  BenchReport rep;
  rep.probe_name = probe.capabilities().name;
  c.caps = probe.capabilities();
  c.hand = hand;
  c.centre_mm = 0.5 * (c.caps.workspace_min_mm + c.caps.workspace_max_mm);
  BenchLoop loop(probe, hand, c.settings.max_force_n, clock, realtime);
  for (std::string_view name : kStepNames) {
    if (!c.settings.wants(name)) continue;
    const std::string step(name);
    if (stop.load()) {
      rep.interrupted = true;
      break;
    }
    StepResult res;
    std::string why;
    const std::vector<Phase> phases = planStep(step, c, why);
    if (phases.empty()) {
      res.name = step;
      res.outcome = StepResult::kSkipped;
      res.notes.push_back("skipped: " + why);
    } else {
      if (io.before) io.before(step, stepPrompt(step, c));
      std::function<void(const Sample&)> live;
      if (io.live) live = [&](const Sample& s) { io.live(step, s); };
      const StepRun run = loop.run(phases, stop, live, io.idle);
      res = analyseStep(step, run, c);
      if (run.interrupted) rep.interrupted = true;
    }
    if (io.after) io.after(res);
    rep.steps.push_back(std::move(res));
    if (rep.interrupted) break;
  }
  probe.setSafe();
  rep.device_thread_fifo = probe.deviceThreadRealtime();  // by now the thread has long started
  return rep;
}

std::string reportText(const BenchReport& r) {
  std::string out = "probe-test: " + r.probe_name + " (--device " + r.device + (r.config.empty() ? "" : ", " + r.config) + ")\n";
  if (r.device_thread_fifo) out += "  (its device thread runs SCHED_FIFO, a step below the bench's loop)\n";
  for (const StepResult& s : r.steps) {
    const char* what = s.outcome == StepResult::kPassed ? "PASS" : s.outcome == StepResult::kFailed ? "FAIL" : "skip";
    out += std::string("  ") + what + "  " + s.name + "\n";
    for (const std::string& n : s.notes) out += "        " + n + "\n";
    for (const std::string& f : s.failures) out += "        FAIL: " + f + "\n";
  }
  out += r.interrupted ? "interrupted: the probe was left in its safe state\n" : r.passed() ? "all checks passed\n" : "a check failed\n";
  return out;
}

nlohmann::ordered_json reportJson(const BenchReport& r, const BenchContext& c) {
  nlohmann::ordered_json j;
  j["device"] = r.device;
  j["probe"] = r.probe_name;
  j["config"] = r.config;
  j["device_thread_fifo"] = r.device_thread_fifo;
  j["script"] = c.settings.source;
  j["passed"] = r.passed();
  j["interrupted"] = r.interrupted;
  nlohmann::ordered_json steps = nlohmann::ordered_json::array();
  for (const StepResult& s : r.steps) {
    nlohmann::ordered_json e;
    e["step"] = s.name;
    e["outcome"] = s.outcome == StepResult::kPassed ? "passed" : s.outcome == StepResult::kFailed ? "failed" : "skipped";
    e["figures"] = s.figures;
    e["failures"] = s.failures;
    e["notes"] = s.notes;
    steps.push_back(e);
  }
  j["steps"] = steps;
  return j;
}

namespace {

// JSON as a person writes a config: objects one key a line, arrays of numbers (and
// arrays of those) on one line.
bool flat(const nlohmann::ordered_json& v) {
  if (!v.is_array()) return !v.is_object();
  for (const auto& e : v)
    if (e.is_object() || (e.is_array() && !flat(e))) return false;
  return true;
}
void write(const nlohmann::ordered_json& v, int indent, std::string& out) {
  if (flat(v)) {
    std::string s = v.dump();
    std::string spaced;
    for (size_t i = 0; i < s.size(); ++i) {  // "[1,2]" -> "[1, 2]" outside strings
      spaced += s[i];
      if (s[i] == ',' && v.is_array()) spaced += ' ';
    }
    out += spaced;
    return;
  }
  const std::string pad(size_t(indent + 2), ' ');
  const bool obj = v.is_object();
  out += obj ? "{\n" : "[\n";
  size_t i = 0;
  for (auto it = v.begin(); it != v.end(); ++it, ++i) {
    out += pad;
    if (obj) out += nlohmann::ordered_json(it.key()).dump() + ": ";
    write(*it, indent + 2, out);
    out += i + 1 < v.size() ? ",\n" : "\n";
  }
  out += std::string(size_t(indent), ' ') + (obj ? "}" : "]");
}

nlohmann::ordered_json signs(const glm::dvec3& v) { return nlohmann::ordered_json::array({int(v.x), int(v.y), int(v.z)}); }

nlohmann::ordered_json triple(const glm::dvec3& v) {
  const auto r = [](double x) { return std::round(x * 10000.0) / 10000.0; };
  return nlohmann::ordered_json::array({r(v.x), r(v.y), r(v.z)});
}

}  // namespace

std::string calibratedConfig(const std::string& path, const std::string& out_path, const BenchContext& c,
                             std::vector<std::string>* changes) {
  if (path.empty()) throw InputError("--write-config", "needs a device config to start from (--device hid, usb or falcon)");
  const std::string text = cfg::readTextFile(path, "device config");
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(path, std::string("not JSON: ") + e.what());
  }
  const std::string backend = deviceConfigBackend(path);
  ProbeCalibration old;
  if (backend == "hid") {
    old = HidMap::load(path).calibration;
  } else {
    old = UsbProbeConfig::load(path).calibration;
  }
  std::vector<std::string> said;
  ProbeCalibration now = old;
  now.axis_sign = old.axis_sign * c.axis_sign;
  now.axis_scale = old.axis_scale * c.axis_scale;
  now.force_sign = old.force_sign * c.force_sign;
  for (int a = 0; a < 3; ++a) {
    const char* n = a == 0 ? "x" : a == 1 ? "y" : "z";
    if (c.axis_sign[a] < 0) said.push_back(std::string("axis ") + n + " flipped");
    if (c.axis_scale[a] != 1.0) said.push_back(std::string("axis ") + n + " scaled by " + std::to_string(c.axis_scale[a]));
    if (c.force_sign[a] < 0) said.push_back(std::string("force ") + n + " flipped");
  }
  if (c.force_ratio > 0.0 && std::abs(c.force_ratio - 1.0) > 0.005) {
    if (backend == "falcon") {
      double n = falcon::Geometry{}.newton_mm_per_count;
      if (j.contains("geometry") && j["geometry"].contains("newton_mm_per_count")) n = j["geometry"]["newton_mm_per_count"].get<double>();
      const double fixed = n * c.force_ratio;
      j["geometry"]["newton_mm_per_count"] = std::round(fixed * 1e6) / 1e6;
      said.push_back("geometry.newton_mm_per_count " + std::to_string(n) + " -> " + std::to_string(fixed));
    } else {
      now.force_scale = old.force_scale / c.force_ratio;
      said.push_back("force_scale " + std::to_string(now.force_scale));
    }
  }
  if (c.stability_measured && c.stable_k_n_per_mm > 0.0) {
    now.stable_stiffness_n_per_mm = std::round(c.stable_k_n_per_mm * 1000.0) / 1000.0;
    said.push_back("stable_stiffness_n_per_mm " + std::to_string(now.stable_stiffness_n_per_mm));
  }
  if (c.swapped) said.push_back("NOT fixed: an axis shows on another; swap their offsets in the report layout by hand");
  if (!now.identity()) {
    nlohmann::ordered_json cal;
    cal["axis_sign"] = signs(now.axis_sign);
    cal["axis_scale"] = triple(now.axis_scale);
    cal["force_sign"] = signs(now.force_sign);
    cal["force_scale"] = std::round(now.force_scale * 1e6) / 1e6;
    if (now.stable_stiffness_n_per_mm > 0.0) cal["stable_stiffness_n_per_mm"] = now.stable_stiffness_n_per_mm;
    j["calibration"] = cal;
  } else {
    j.erase("calibration");
  }
  if (c.workspace_measured) {
    // The swept box in the frame the config reports, undoing the calibration's own
    // mapping where it changed: the workspace is what the backend reports.
    glm::dvec3 lo = c.workspace_min_mm, hi = c.workspace_max_mm;
    const glm::dvec3 k = c.axis_sign * c.axis_scale;  // corrections applied after the old mapping
    const glm::dvec3 a = lo * k, b = hi * k;
    lo = glm::min(a, b);
    hi = glm::max(a, b);
    const glm::dvec3 m = now.axis_sign * now.axis_scale;  // the new mapping, undone to the backend's frame
    const glm::dvec3 ra = lo / m, rb = hi / m;
    j["workspace_mm"] = nlohmann::ordered_json::array({triple(glm::min(ra, rb)), triple(glm::max(ra, rb))});
    said.push_back("workspace_mm the swept box");
  }
  if (j.contains("$schema") && j["$schema"].is_string()) {
    const fs::path schema = fs::absolute(fs::path(path).parent_path() / j["$schema"].get<std::string>()).lexically_normal();
    const fs::path dir = fs::absolute(fs::path(out_path)).parent_path();
    j["$schema"] = schema.lexically_relative(dir).generic_string();
  }
  std::string out;
  write(j, 0, out);
  out += "\n";
  // Read back as a session would.
  if (backend == "hid") {
    (void)HidMap::parse(out, out_path);
  } else {
    (void)UsbProbeConfig::parse(out, out_path, fs::path(out_path).parent_path().string());
  }
  if (changes) *changes = said;
  return out;
}

}  // namespace microsim::bench
