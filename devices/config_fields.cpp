#include "devices/config_fields.h"

#include "scene/error.h"

namespace microsim::cfg {
using nlohmann::json;

void Fields::fail(const std::string& field, const std::string& what) const {
  throw InputError(src, "field '" + field + "': " + what);
}

double Fields::num(const json& o, const char* key, const std::string& at, double lo, double hi, double dflt) const {
  if (!o.contains(key)) return dflt;
  if (!o[key].is_number() || !(o[key].get<double>() >= lo && o[key].get<double>() <= hi))
    fail(at + key, "expected a number in " + std::to_string(lo) + ".." + std::to_string(hi));
  return o[key].get<double>();
}

uint16_t Fields::id(const json& o, const char* key, const std::string& at) const {
  if (!o.contains(key)) fail(at + key, "required");
  const json& v = o[key];
  if (v.is_number_unsigned() && v.get<uint64_t>() <= 0xffff) return uint16_t(v.get<uint64_t>());
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    size_t used = 0;
    unsigned long x = 0;
    try {
      x = std::stoul(s, &used, 0);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == s.size() && used > 0 && x <= 0xffff) return uint16_t(x);
  }
  fail(at + key, "expected a 16-bit id (a number or \"0x....\")");
}

void Fields::workspace(const json& j, glm::dvec3& min_mm, glm::dvec3& max_mm) const {
  if (!j.contains("workspace_mm")) return;
  const json& w = j["workspace_mm"];
  if (!w.is_array() || w.size() != 2 || !w[0].is_array() || !w[1].is_array() || w[0].size() != 3 || w[1].size() != 3)
    fail("workspace_mm", "expected [[x0, y0, z0], [x1, y1, z1]]");
  for (int a = 0; a < 3; ++a) {
    if (!w[0][size_t(a)].is_number() || !w[1][size_t(a)].is_number()) fail("workspace_mm", "expected numbers");
    min_mm[a] = w[0][size_t(a)].get<double>();
    max_mm[a] = w[1][size_t(a)].get<double>();
    if (!(max_mm[a] > min_mm[a])) fail("workspace_mm", "max must exceed min on every axis");
  }
}

std::string Fields::str(const json& o, const char* key, const std::string& dflt) const {
  if (!o.contains(key)) return dflt;
  if (!o[key].is_string()) fail(key, "expected a string");
  return o[key].get<std::string>();
}

}  // namespace microsim::cfg
