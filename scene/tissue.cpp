#include "scene/tissue.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "scene/error.h"
#include "scene/volume.h"

namespace microsim {

TissueTable::TissueTable() {
  for (size_t i = 0; i < t_.size(); ++i) t_[i].name = std::to_string(i);
  t_[kLabelNone] = {"none", 0.0, 0.0, 0.0, false};
  t_[kLabelSkin] = {"skin", 0.25, 0.001, 2500.0, false};
  t_[kLabelSkull] = {"skull", 1.5, 0.002, 400.0, false};
  t_[kLabelCsf] = {"csf", 0.0, 0.0005, 6000.0, false};
  t_[kLabelBrain] = {"brain", 0.12, 0.001, 3000.0, false};
  t_[kLabelVessel] = {"vessel", 0.2, 0.001, 2500.0, false};
  t_[kLabelTumour] = {"tumour", 0.18, 0.001, 3000.0, true};
}

TissueTable TissueTable::parse(std::string_view text, const std::string& source) {
  using nlohmann::json;
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(source, "not a JSON object");
  if (!j.contains("tissues") || !j["tissues"].is_object())
    throw InputError(source, "field 'tissues': expected an object keyed by label number");
  TissueTable t;
  for (const auto& item : j["tissues"].items()) {
    // Not a structured binding: clang 14 cannot capture one in the lambda below.
    const std::string& key = item.key();
    const json& v = item.value();
    const std::string f = "tissues." + key;
    if (key.empty() || key.size() > 3 || key.find_first_not_of("0123456789") != std::string::npos || std::stoi(key) > 255)
      throw InputError(source, "field '" + f + "': key must be a label number 0..255");
    if (!v.is_object()) throw InputError(source, "field '" + f + "': expected an object");
    TissueProps& p = t.t_[size_t(std::stoi(key))];
    auto num = [&](const char* name, double& out, double hi) {
      if (!v.contains(name)) return;
      if (!v[name].is_number() || !(v[name].get<double>() >= 0.0 && v[name].get<double>() <= hi))
        throw InputError(source, "field '" + f + "." + name + "': expected a number in 0.." + std::to_string(hi));
      out = v[name].get<double>();
    };
    if (v.contains("name")) {
      if (!v["name"].is_string()) throw InputError(source, "field '" + f + ".name': expected a string");
      p.name = v["name"].get<std::string>();
    }
    num("stiffness_n_per_mm", p.stiffness_n_per_mm, 100.0);
    num("damping_n_s_per_mm", p.damping_n_s_per_mm, 10.0);
    num("removal_per_s", p.removal_per_s, 1e7);
    if (v.contains("target")) {
      if (!v["target"].is_boolean()) throw InputError(source, "field '" + f + ".target': expected true or false");
      p.target = v["target"].get<bool>();
    }
  }
  return t;
}

TissueTable TissueTable::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open tissue table");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

}  // namespace microsim
