#pragma once
// What a bench run asks of the integrator and how long each step takes: from
// `probe-test --script F` (the answers to its prompts, for CI and for repeat runs) or
// the defaults. Parsing: setup time, throws InputError naming the file and field.
//
//   { "steps": ["reports", "axes", "workspace", "force_direction", "force_scale", "stability"],
//     "travel_mm": 40,        // axes: how far the integrator moves along each axis (a ruler)
//     "mass_kg": 0.1,         // force scale: the known mass hung on the handle
//     "gravity": "-y",        // which way it pulls, in the device frame
//     "force_n": 1.0,         // force direction: the push along each axis
//     "spring_n_per_mm": 0.5, // force scale: the virtual spring the mass hangs on
//     "max_force_n": 4.0,     // the bench's own cap (under the device's)
//     "ladder": {"start_n_per_mm": 0.1, "ratio": 1.5},  // stability: the stiffness rungs
//     "seconds": {"reports": 2, "axis": 4, "workspace": 6, "force_axis": 2.5, "force_scale": 5, "rung": 1} }
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace microsim::bench {

inline constexpr std::array<std::string_view, 6> kStepNames{"reports", "axes", "workspace", "force_direction", "force_scale",
                                                            "stability"};

struct BenchSettings {
  std::vector<std::string> steps{kStepNames.begin(), kStepNames.end()};
  double travel_mm = 40.0;
  double mass_kg = 0.1;
  glm::dvec3 gravity{0.0, 0.0, -1.0};  // a unit axis
  bool gravity_given = false;          // else the backend's own (falcon: -y)
  double force_n = 1.0;
  double spring_n_per_mm = 0.5;
  double max_force_n = 4.0;
  double ladder_start_n_per_mm = 0.1, ladder_ratio = 1.5;  // stability: the first rung, and each next's ratio
  double reports_s = 2.0, axis_s = 4.0, workspace_s = 6.0, force_axis_s = 2.5, force_scale_s = 5.0, rung_s = 1.0;
  bool scripted = false;  // from a file: no waiting for Enter between steps
  std::string source;     // the script file, or "" for the defaults

  bool wants(std::string_view step) const;
  static BenchSettings parse(std::string_view json, const std::string& source);
  static BenchSettings load(const std::string& path);
};

// "+x" .. "-z" as a unit vector; false for anything else.
bool parseAxis(std::string_view s, glm::dvec3& out) noexcept;
const char* axisName(int a) noexcept;  // "x", "y", "z"

}  // namespace microsim::bench
