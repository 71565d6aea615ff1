#include "render/transfer_function.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include "scene/config_reader.h"
#include "scene/error.h"

namespace microsim {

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

// The keys of a transfer-function file (config/tf/*.json) and of each label's style
// (LabelStyle).
constexpr std::string_view kTfKeys[]{"reference_step_mm", "intensity", "shading", "labels"};
constexpr std::string_view kLabelStyleKeys[]{"name", "color", "opacity", "visible", "shading"};
constexpr std::string_view kShadingKeys[]{"ambient", "diffuse", "specular", "shininess"};

// The fields `o` names, over `m`.
Material readMaterial(const cfg::Object& o, Material m) {
  m.ambient = float(o.number("ambient", 0.0, 1.0, m.ambient));
  m.diffuse = float(o.number("diffuse", 0.0, 1.0, m.diffuse));
  m.specular = float(o.number("specular", 0.0, 1.0, m.specular));
  m.shininess = float(o.number("shininess", 1.0, 256.0, m.shininess));
  return m;
}

TransferFunction TransferFunction::parse(std::string_view text, const std::string& source) {
  const cfg::Json j = cfg::parseObjectText(text, source);
  const cfg::Object top(j, source, "", kTfKeys);
  TransferFunction tf;
  tf.reference_step_mm_ = top.number("reference_step_mm", 1e-3, 1e3, tf.reference_step_mm_);
  const cfg::Json& ramp = top.array("intensity", 2, "at least two control points [v, r, g, b, a]");
  std::vector<std::array<double, 5>> pts;
  for (size_t k = 0; k < ramp.size(); ++k) {
    const std::string f = "intensity[" + std::to_string(k) + "]";
    const cfg::Json& p = ramp[k];
    if (!p.is_array() || p.size() != 5) throw InputError(source, "field '" + f + "': expected [v, r, g, b, a]");
    std::array<double, 5> a{};
    for (size_t c = 0; c < 5; ++c) {
      const double hi = c == 0 ? 255.0 : 1.0;
      if (!p[c].is_number() || !(p[c].get<double>() >= 0.0 && p[c].get<double>() <= hi))
        throw InputError(source, "field '" + f + "[" + std::to_string(c) + "]': expected a number in 0.." + cfg::formatNumber(hi));
      a[c] = p[c].get<double>();
    }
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
  Material base;
  if (top.has("shading")) base = readMaterial(top.child("shading", kShadingKeys), base);
  for (LabelStyle& s : tf.labels_) s.material = base;
  if (top.has("labels")) {
    top.eachLabel("labels", kLabelStyleKeys, [&](int label, const cfg::Object& o) {
      LabelStyle& s = tf.labels_[size_t(label)];
      if (o.has("shading")) s.material = readMaterial(o.child("shading", kShadingKeys), base);
      s.name = o.text("name", s.name);
      if (o.has("color")) {
        const std::vector<double> c = o.numbers("color", 3, 0.0, 1.0, "[r, g, b]");
        s.color = glm::vec3(float(c[0]), float(c[1]), float(c[2]));
      }
      s.opacity = float(o.number("opacity", 0.0, 16.0, s.opacity));
      s.visible = o.flag("visible", s.visible);
    });
  }
  tf.rebuild();
  return tf;
}

TransferFunction TransferFunction::load(const std::string& path) {
  return parse(cfg::readTextFile(path, "transfer function"), path);
}

}  // namespace microsim
