#include "rt/scenario.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "scene/error.h"

namespace microsim {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Reader {
  const std::string& src;
  std::string base;
  double num(const json& o, const std::string& key, double lo, double hi, double dflt, const std::string& at) const {
    if (!o.contains(key)) return dflt;
    const json& v = o[key];
    if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi))
      throw InputError(src, "field '" + at + key + "': expected a number in " + std::to_string(lo) + ".." + std::to_string(hi));
    return v.get<double>();
  }
  std::string str(const json& o, const std::string& key, const std::string& at, bool path) const {
    if (!o.contains(key)) return {};
    if (!o[key].is_string()) throw InputError(src, "field '" + at + key + "': expected a string");
    std::string s = o[key].get<std::string>();
    if (path && !s.empty() && s.rfind("phantom:", 0) != 0 && !fs::path(s).is_absolute()) s = (fs::path(base) / s).string();
    return s;
  }
  glm::dvec3 vec3(const json& o, const std::string& key, const std::string& at) const {
    const json& v = o[key];
    if (!v.is_array() || v.size() != 3) throw InputError(src, "field '" + at + key + "': expected [x, y, z]");
    glm::dvec3 r;
    for (int a = 0; a < 3; ++a) {
      if (!v[size_t(a)].is_number()) throw InputError(src, "field '" + at + key + "': expected numbers");
      r[a] = v[size_t(a)].get<double>();
    }
    return r;
  }
  ViewSpec view(const json& o, const std::string& at) const {
    ViewSpec v;
    if (!o.is_object()) throw InputError(src, "field '" + at + "': expected an object");
    const std::string p = at + ".";
    if (o.contains("target_mm")) {
      v.target_mm = vec3(o, "target_mm", p);
      v.has_target = true;
    }
    v.azimuth_deg = num(o, "azimuth_deg", -360, 360, v.azimuth_deg, p);
    v.elevation_deg = num(o, "elevation_deg", -90, 90, v.elevation_deg, p);
    v.distance_mm = num(o, "distance_mm", 0, 1e4, v.distance_mm, p);
    v.fov_deg = num(o, "fov_deg", 1, 170, v.fov_deg, p);
    v.width = int(num(o, "width", 16, 4096, v.width, p));
    v.height = int(num(o, "height", 16, 4096, v.height, p));
    v.stereo_base_mm = num(o, "stereo_base_mm", 0, 100, 0, p);
    return v;
  }
};

bool available(const std::string& volume) {
  std::error_code ec;
  return volume.rfind("phantom:", 0) == 0 || fs::exists(volume, ec);
}

}  // namespace

Scenario loadScenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open scenario");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string base = fs::path(path).parent_path().parent_path().string();
  return parseScenario(ss.str(), path, base.empty() ? "." : base);
}

Scenario parseScenario(std::string_view text, const std::string& path, const std::string& base_dir) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(path, "not a JSON object");
  Reader r{path, base_dir};
  Scenario s;
  s.file = path;
  s.name = r.str(j, "name", "", false);
  s.tissues = r.str(j, "tissues", "", true);
  s.tf = r.str(j, "tf", "", true);
  s.microscope_tf = r.str(j, "microscope_tf", "", true);
  if (j.contains("encode")) {
    const json& e = j["encode"];
    s.encode.min_edge = int(r.num(e, "min_edge", 1, 64, 8, "encode."));
    s.encode.variance = r.num(e, "variance", 0, 1e6, 0, "encode.");
    s.encode.threshold = int(r.num(e, "threshold", -1, 255, 0, "encode."));
  }
  s.spare_nodes = size_t(r.num(j, "spare_nodes", 0, 1e7, double(s.spare_nodes), ""));
  s.spare_bricks = size_t(r.num(j, "spare_bricks", 0, 1e7, double(s.spare_bricks), ""));
  if (j.contains("atlas_borders")) {
    const std::string b = r.str(j, "atlas_borders", "", false);
    const auto named = atlasBordersNamed(b);
    if (!named) throw InputError(path, "field 'atlas_borders': '" + b + "' is not copied or none");
    s.atlas_borders = *named;
  }
  if (j.contains("tool")) {
    const json& t = j["tool"];
    const std::string kind = r.str(t, "kind", "tool.", false);
    if (!kind.empty()) s.tool = instrumentKindFromName(kind);
    s.tool_radius_mm = r.num(t, "radius_mm", 0.1, 50, s.tool_radius_mm, "tool.");
  }
  if (!j.contains("variants") || !j["variants"].is_array() || j["variants"].empty())
    throw InputError(path, "field 'variants': expected a non-empty array");
  for (size_t i = 0; i < j["variants"].size(); ++i) {
    const json& v = j["variants"][i];
    const std::string at = "variants[" + std::to_string(i) + "].";
    if (!v.is_object()) throw InputError(path, "field '" + at + "': expected an object");
    const std::string vol = r.str(v, "volume", at, true);
    if (vol.empty()) throw InputError(path, "field '" + at + "volume': required");
    if (!available(vol)) continue;
    s.volume = vol;
    s.source.labels = r.str(v, "labels", at, true);
    s.source.brain_mask = r.str(v, "brain_mask", at, true);
    if (v.contains("tumour")) {
      const json& t = v["tumour"];
      if (!t.is_array() || t.size() != 4) throw InputError(path, "field '" + at + "tumour': expected [x, y, z, radius_mm]");
      TumourSpec ts;
      for (size_t a = 0; a < 4; ++a)
        if (!t[a].is_number()) throw InputError(path, "field '" + at + "tumour': expected numbers");
      for (int a = 0; a < 3; ++a) ts.centre_mm[a] = t[size_t(a)].get<double>();
      ts.radius_mm = t[3].get<double>();
      if (!(ts.radius_mm > 0.0)) throw InputError(path, "field '" + at + "tumour': radius must be positive");
      s.source.tumour = ts;
    }
    s.probe_script = r.str(v, "probe_script", at, true);
    if (s.probe_script.empty()) throw InputError(path, "field '" + at + "probe_script': required");
    if (v.contains("microscope")) s.microscope = r.view(v["microscope"], at + "microscope");
    if (v.contains("supervisor")) s.supervisor = r.view(v["supervisor"], at + "supervisor");
    return s;
  }
  throw InputError(path, "no variant's volume is available (install mricron-data, or add a phantom variant)");
}

}  // namespace microsim
