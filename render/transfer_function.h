#pragma once
// Transfer functions: intensity -> colour and opacity, and per-label colour, opacity
// and visibility (planning mode hides whole tissues). No GL; shared by the GL
// renderers and the CPU reference so that both classify samples identically.
// Changing a transfer function never touches the LLO.
//
// File format (config/tf/*.json):
//   { "reference_step_mm": 1.0,               // Δs₀: the step the opacities are for
//     "intensity": [[v, r, g, b, a], ...],    // control points, v in 0..255, rgba in 0..1,
//                                             // linearly interpolated, v ascending
//     "shading": {"ambient": a, "diffuse": d, "specular": s, "shininess": n},  // optional
//     "labels": { "1": {"name": "skin", "color": [r, g, b], "opacity": 1.0, "visible": true,
//                       "shading": {...}}, ... } }
// Labels not listed keep colour (1, 1, 1), opacity 1 and are visible. A label's
// "shading" overrides the fields it names of the top-level one (render/lighting.h).
#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "render/lighting.h"

namespace microsim {

class TransferFunction {
 public:
  static constexpr int kIntensities = 256;
  static constexpr int kLabels = 256;

  TransferFunction();  // a plain grey ramp, every label visible
  // Throws InputError naming the file and field.
  static TransferFunction load(const std::string& path);
  static TransferFunction parse(std::string_view json, const std::string& source);

  // Hides labels by name or number ("skin,skull" or "1,2"); throws InputError for an
  // unknown name.
  void hide(const std::string& list);
  void setVisible(uint8_t label, bool visible) noexcept;
  bool visible(uint8_t label) const noexcept { return labels_[label].visible; }
  const std::string& labelName(uint8_t label) const noexcept { return labels_[label].name; }

  double referenceStepMm() const noexcept { return reference_step_mm_; }
  // Changes whenever the table changes (process-wide unique).
  uint64_t version() const noexcept { return version_; }
  void setReferenceStepMm(double s) noexcept { reference_step_mm_ = s; }

  // Straight (not premultiplied) RGBA of a sample with integer intensity i and label l.
  glm::vec4 entry(int i, uint8_t l) const noexcept { return lut_[size_t(l) * kIntensities + size_t(i)]; }
  // The lighting coefficients of label l.
  const Material& material(uint8_t l) const noexcept { return labels_[l].material; }
  // Linear in intensity between integer entries, as both renderers sample it.
  glm::vec4 classify(float intensity, uint8_t l) const noexcept;
  // A copy whose opacities are corrected for sampling every step_mm instead of the
  // reference step: α' = 1 − (1 − α)^(step/Δs₀), entry by entry. Both renderers
  // classify with this table, so no per-sample pow() is needed.
  TransferFunction correctedFor(double step_mm) const;
  // The combined table, label-major: kLabels rows of kIntensities RGBA entries.
  const std::vector<glm::vec4>& table() const noexcept { return lut_; }
  // Largest opacity over intensities [lo, hi] for any label in `label_mask`
  // (bit l: label l; bit 31: labels >= 31). Zero means the octant is invisible.
  float maxAlpha(uint8_t lo, uint8_t hi, uint32_t label_mask) const noexcept;

 private:
  struct LabelStyle {
    std::string name;
    glm::vec3 color{1.0f};
    float opacity = 1.0f;
    bool visible = true;
    Material material;
  };
  void rebuild();
  std::vector<glm::vec4> ramp_;  // kIntensities entries
  std::array<LabelStyle, kLabels> labels_;
  std::vector<glm::vec4> lut_;
  double reference_step_mm_ = 1.0;
  uint64_t version_ = 0;
};

}  // namespace microsim
