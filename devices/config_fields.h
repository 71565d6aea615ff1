#pragma once
// Field readers shared by the device config parsers (HID maps, USB and Falcon
// configs): each failure throws InputError naming the file, the field and what was
// wrong. Setup time only (allocates, throws).
#include <nlohmann/json.hpp>

#include <glm/glm.hpp>
#include <string>

namespace microsim::cfg {

struct Fields {
  const std::string& src;
  [[noreturn]] void fail(const std::string& field, const std::string& what) const;
  // A number in lo..hi, or dflt when the key is absent.
  double num(const nlohmann::json& o, const char* key, const std::string& at, double lo, double hi, double dflt) const;
  // A 16-bit id given as a number or a string such as "0x0403"; required.
  uint16_t id(const nlohmann::json& o, const char* key, const std::string& at) const;
  // "workspace_mm": [[x0, y0, z0], [x1, y1, z1]] when present (max > min per axis).
  void workspace(const nlohmann::json& o, glm::dvec3& min_mm, glm::dvec3& max_mm) const;
  std::string str(const nlohmann::json& o, const char* key, const std::string& dflt) const;
};

}  // namespace microsim::cfg
