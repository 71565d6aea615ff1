#include "rt/bench/bench_settings.h"

#include <algorithm>

#include "scene/config_reader.h"
#include "scene/error.h"

namespace microsim::bench {

namespace {
constexpr std::string_view kKeys[]{"steps", "travel_mm", "mass_kg", "gravity", "force_n", "spring_n_per_mm", "max_force_n",
                                   "ladder", "seconds"};
constexpr std::string_view kLadderKeys[]{"start_n_per_mm", "ratio"};
constexpr std::string_view kSecondsKeys[]{"reports", "axis", "workspace", "force_axis", "force_scale", "rung"};
}  // namespace

bool BenchSettings::wants(std::string_view step) const {
  return std::find(steps.begin(), steps.end(), step) != steps.end();
}

bool parseAxis(std::string_view s, glm::dvec3& out) noexcept {
  if (s.size() != 2 || (s[0] != '+' && s[0] != '-') || s[1] < 'x' || s[1] > 'z') return false;
  out = glm::dvec3(0.0);
  out[s[1] - 'x'] = s[0] == '+' ? 1.0 : -1.0;
  return true;
}

const char* axisName(int a) noexcept { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

BenchSettings BenchSettings::parse(std::string_view text, const std::string& source) {
  const cfg::Json j = cfg::parseObjectText(text, source);
  const cfg::Object o(j, source, "", kKeys);
  BenchSettings s;
  s.scripted = true;
  s.source = source;
  if (o.has("steps")) {
    const cfg::Json& a = o.array("steps", 1, "a non-empty array of step names");
    s.steps.clear();
    for (size_t i = 0; i < a.size(); ++i) {
      const std::string where = "steps[" + std::to_string(i) + "]";
      if (!a[i].is_string()) throw InputError(source, "field '" + where + "': expected a step name");
      const std::string name = a[i].get<std::string>();
      if (std::find(kStepNames.begin(), kStepNames.end(), name) == kStepNames.end())
        throw InputError(source, "field '" + where + "': '" + name +
                                     "' is not a step (reports, axes, workspace, force_direction, force_scale, stability)");
      if (s.wants(name)) throw InputError(source, "field '" + where + "': '" + name + "' is listed twice");
      s.steps.push_back(name);
    }
  }
  s.travel_mm = o.number("travel_mm", 5.0, 500.0, s.travel_mm);
  s.mass_kg = o.number("mass_kg", 0.01, 5.0, s.mass_kg);
  if (o.has("gravity")) {
    const std::string g = o.requiredText("gravity");
    if (!parseAxis(g, s.gravity)) o.fail("gravity", "'" + g + "' is not one of +x, -x, +y, -y, +z, -z");
    s.gravity_given = true;
  }
  s.force_n = o.number("force_n", 0.05, 10.0, s.force_n);
  s.spring_n_per_mm = o.number("spring_n_per_mm", 0.01, 10.0, s.spring_n_per_mm);
  s.max_force_n = o.number("max_force_n", 0.1, 20.0, s.max_force_n);
  if (o.has("ladder")) {
    const cfg::Object l = o.child("ladder", kLadderKeys);
    s.ladder_start_n_per_mm = l.number("start_n_per_mm", 0.001, 100, s.ladder_start_n_per_mm);
    s.ladder_ratio = l.number("ratio", 1.05, 4.0, s.ladder_ratio);
  }
  if (o.has("seconds")) {
    const cfg::Object t = o.child("seconds", kSecondsKeys);
    s.reports_s = t.number("reports", 0.5, 600, s.reports_s);
    s.axis_s = t.number("axis", 2.0, 600, s.axis_s);
    s.workspace_s = t.number("workspace", 1.0, 600, s.workspace_s);
    s.force_axis_s = t.number("force_axis", 1.0, 600, s.force_axis_s);
    s.force_scale_s = t.number("force_scale", 2.0, 600, s.force_scale_s);
    s.rung_s = t.number("rung", 0.4, 60, s.rung_s);
  }
  return s;
}

BenchSettings BenchSettings::load(const std::string& path) { return parse(cfg::readTextFile(path, "bench script"), path); }

}  // namespace microsim::bench
