#include "devices/config_fields.h"

#include <string>

namespace microsim::cfg {

uint16_t deviceId(const Object& o, std::string_view key) {
  const Json& v = o.at(key);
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
  o.fail(key, "expected a 16-bit id (a number or \"0x....\")");
}

void workspace(const Object& o, glm::dvec3& min_mm, glm::dvec3& max_mm) {
  if (!o.has("workspace_mm")) return;
  const Json& w = o.at("workspace_mm");
  if (!w.is_array() || w.size() != 2 || !w[0].is_array() || !w[1].is_array() || w[0].size() != 3 || w[1].size() != 3)
    o.fail("workspace_mm", "expected [[x0, y0, z0], [x1, y1, z1]]");
  for (size_t a = 0; a < 3; ++a) {
    if (!w[0][a].is_number() || !w[1][a].is_number()) o.fail("workspace_mm", "expected numbers");
    min_mm[int(a)] = w[0][a].get<double>();
    max_mm[int(a)] = w[1][a].get<double>();
    if (!(max_mm[int(a)] > min_mm[int(a)])) o.fail("workspace_mm", "max must exceed min on every axis");
  }
}

}  // namespace microsim::cfg
