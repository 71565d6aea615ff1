#include "render/transfer_function.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <sstream>

#include "scene/error.h"

namespace microsim {
using nlohmann::json;

TransferFunction::TransferFunction() : ramp_(kIntensities), lut_(size_t(kLabels) * kIntensities) {
  for (int i = 0; i < kIntensities; ++i) {
    const float v = float(i) / 255.0f;
    ramp_[size_t(i)] = glm::vec4(v, v, v, i == 0 ? 0.0f : v * 0.1f);
  }
  for (int l = 0; l < kLabels; ++l) labels_[size_t(l)].name = std::to_string(l);
  rebuild();
}

namespace {
std::atomic<uint64_t> g_tf_version{0};
}

void TransferFunction::rebuild() {
  version_ = ++g_tf_version;
  for (int l = 0; l < kLabels; ++l) {
    const LabelStyle& s = labels_[size_t(l)];
    for (int i = 0; i < kIntensities; ++i) {
      const glm::vec4 r = ramp_[size_t(i)];
      lut_[size_t(l) * kIntensities + size_t(i)] =
          s.visible ? glm::vec4(glm::vec3(r) * s.color, std::clamp(r.a * s.opacity, 0.0f, 1.0f)) : glm::vec4(0.0f);
    }
  }
}

glm::vec4 TransferFunction::classify(float intensity, uint8_t l) const noexcept {
  const float v = std::clamp(intensity, 0.0f, 255.0f);
  const int i0 = std::min(int(v), 254);
  const float f = v - float(i0);
  const glm::vec4* row = lut_.data() + size_t(l) * kIntensities;
  return row[i0] + (row[i0 + 1] - row[i0]) * f;
}

float TransferFunction::maxAlpha(uint8_t lo, uint8_t hi, uint32_t label_mask) const noexcept {
  float m = 0.0f;
  auto scan = [&](int l) {
    const glm::vec4* row = lut_.data() + size_t(l) * kIntensities;
    for (int i = lo; i <= hi; ++i) m = std::max(m, row[i].a);
  };
  for (int l = 0; l < 31; ++l)
    if (label_mask & (1u << l)) scan(l);
  if (label_mask & (1u << 31))
    for (int l = 31; l < kLabels; ++l) scan(l);
  return m;
}

TransferFunction TransferFunction::correctedFor(double step_mm) const {
  TransferFunction t = *this;
  const double e = step_mm / reference_step_mm_;
  for (glm::vec4& c : t.lut_) c.a = float(1.0 - std::pow(1.0 - std::min(double(c.a), 1.0), e));
  t.reference_step_mm_ = step_mm;
  return t;
}

void TransferFunction::setVisible(uint8_t label, bool visible) noexcept {
  labels_[label].visible = visible;
  rebuild();
}

void TransferFunction::hide(const std::string& list) {
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    int found = -1;
    for (int l = 0; l < kLabels; ++l)
      if (labels_[size_t(l)].name == item) found = l;
    if (found < 0 && std::all_of(item.begin(), item.end(), ::isdigit) && item.size() <= 3 && std::stoi(item) < kLabels)
      found = std::stoi(item);
    if (found < 0) throw InputError("--hide", "unknown label '" + item + "' (not a name in the transfer function, nor 0..255)");
    labels_[size_t(found)].visible = false;
  }
  rebuild();
}

TransferFunction TransferFunction::parse(std::string_view text, const std::string& source) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(source, "not a JSON object");
  TransferFunction tf;
  auto num = [&](const json& v, const std::string& field, double lo, double hi) {
    if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi))
      throw InputError(source, "field '" + field + "': expected a number in " + std::to_string(lo) + ".." + std::to_string(hi));
    return v.get<double>();
  };
  if (j.contains("reference_step_mm")) tf.reference_step_mm_ = num(j["reference_step_mm"], "reference_step_mm", 1e-3, 1e3);
  if (!j.contains("intensity") || !j["intensity"].is_array() || j["intensity"].size() < 2)
    throw InputError(source, "field 'intensity': expected at least two control points [v, r, g, b, a]");
  std::vector<std::array<double, 5>> pts;
  for (size_t k = 0; k < j["intensity"].size(); ++k) {
    const json& p = j["intensity"][k];
    const std::string f = "intensity[" + std::to_string(k) + "]";
    if (!p.is_array() || p.size() != 5) throw InputError(source, "field '" + f + "': expected [v, r, g, b, a]");
    std::array<double, 5> a{};
    a[0] = num(p[0], f + "[0]", 0, 255);
    for (int c = 1; c < 5; ++c) a[size_t(c)] = num(p[size_t(c)], f + "[" + std::to_string(c) + "]", 0, 1);
    if (!pts.empty() && a[0] <= pts.back()[0]) throw InputError(source, "field '" + f + "': intensities must ascend");
    pts.push_back(a);
  }
  for (int i = 0; i < kIntensities; ++i) {
    glm::dvec4 c;
    if (i <= pts.front()[0]) c = {pts.front()[1], pts.front()[2], pts.front()[3], pts.front()[4]};
    else if (i >= pts.back()[0]) c = {pts.back()[1], pts.back()[2], pts.back()[3], pts.back()[4]};
    else {
      size_t k = 1;
      while (pts[k][0] < i) ++k;
      const auto& a = pts[k - 1];
      const auto& b = pts[k];
      const double t = (i - a[0]) / (b[0] - a[0]);
      for (int ch = 0; ch < 4; ++ch) c[ch] = a[size_t(ch) + 1] + t * (b[size_t(ch) + 1] - a[size_t(ch) + 1]);
    }
    tf.ramp_[size_t(i)] = glm::vec4(c);
  }
  if (j.contains("labels")) {
    if (!j["labels"].is_object()) throw InputError(source, "field 'labels': expected an object keyed by label number");
    for (const auto& [key, val] : j["labels"].items()) {
      const std::string f = "labels." + key;
      if (key.empty() || key.size() > 3 || !std::all_of(key.begin(), key.end(), ::isdigit) || std::stoi(key) > 255)
        throw InputError(source, "field '" + f + "': key must be a label number 0..255");
      if (!val.is_object()) throw InputError(source, "field '" + f + "': expected an object");
      LabelStyle& s = tf.labels_[size_t(std::stoi(key))];
      if (val.contains("name")) {
        if (!val["name"].is_string()) throw InputError(source, "field '" + f + ".name': expected a string");
        s.name = val["name"].get<std::string>();
      }
      if (val.contains("color")) {
        const json& c = val["color"];
        if (!c.is_array() || c.size() != 3) throw InputError(source, "field '" + f + ".color': expected [r, g, b]");
        for (int ch = 0; ch < 3; ++ch) s.color[ch] = float(num(c[size_t(ch)], f + ".color", 0, 1));
      }
      if (val.contains("opacity")) s.opacity = float(num(val["opacity"], f + ".opacity", 0, 16));
      if (val.contains("visible")) {
        if (!val["visible"].is_boolean()) throw InputError(source, "field '" + f + ".visible': expected true or false");
        s.visible = val["visible"].get<bool>();
      }
    }
  }
  tf.rebuild();
  return tf;
}

TransferFunction TransferFunction::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open transfer function");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

}  // namespace microsim
