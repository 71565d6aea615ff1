#pragma once
// Gradient lighting (Blinn-Phong) shared by every renderer. The GL shaders
// (render/shaders/volume_prelude.glsl, shadeSample) mirror shadeSample() below; the CPU reference calls
// it. No GL; plain data and pure functions, any thread.
//
// - The normal comes from the gradient of the interpolated scalar field: its central
//   difference at +-1 voxel on each axis, in intensity units per mm. The trilinear
//   interpolant commutes with that difference, so it equals the interpolation of the
//   voxels' own central differences: the dense renderer keeps those in a texture
//   (render/dense_volume.h) and reads a gradient in one fetch, the naive renderer and
//   the CPU reference take the six samples. Edits re-send the differences of their box
//   grown by a voxel, so a cut's wall is lit as it is cut, and nothing goes stale.
//   The atlas renderers (kLeaves, kRegions) sample across brick faces only half a
//   voxel deep, so they take the symmetric four-sample (tetrahedral) difference at
//   +-half a voxel instead (kGradientHalfStepVoxels); the CPU reference takes either
//   (GradientStencil), so that each renderer is judged against its own.
// - Where the gradient is weaker than kMinGradient the sample keeps its classified
//   colour (flat regions do not sparkle); between kMinGradient and twice that the lit
//   colour fades in.
// - Lighting is two-sided: the normal is turned to face the viewer.
// - A sample whose share of the pixel, (1 - alpha so far) * alpha, is below
//   kMinShadeWeight is not lit: it cannot move the pixel by a tenth of a level, and
//   skipping its extra fetches is what keeps a translucent lit frame affordable.
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>

#include "render/camera.h"

namespace microsim {

// Phong-style coefficients; the transfer function holds one per label.
struct Material {
  float ambient = 0.3f, diffuse = 0.7f, specular = 0.25f, shininess = 24.0f;
};

struct Lighting {
  bool on = false;
  // The microscope's coaxial light: at the eye, along each ray. Otherwise a
  // directional light azimuth_deg to the right of and elevation_deg above the
  // direction the view looks from.
  bool coaxial = true;
  double azimuth_deg = 0.0, elevation_deg = 0.0;

  // Unit vector from the scene towards a directional light (world space).
  glm::dvec3 towardsLight(const Camera& cam) const noexcept;
};

// How a renderer differentiates the field (see above).
enum class GradientStencil : uint8_t {
  kCentral,      // +-kGradientStepVoxels on each axis: the dense and naive renderers
  kTetrahedral,  // four samples at +-kGradientHalfStepVoxels: the atlas renderers
};
inline constexpr double kGradientStepVoxels = 1.0;      // the central difference's h
inline constexpr double kGradientHalfStepVoxels = 0.5;  // the atlas renderers' tetrahedral h
inline constexpr double kMinGradient = 6.0;       // [intensity units per mm]
inline constexpr double kMinShadeWeight = 1.0 / 4096.0;

// Parses "AZ,EL" in degrees (each within -180..180 and -90..90) into a directional
// light; throws InputError naming `field`.
Lighting directionalLight(const std::string& text, const std::string& field);

// The lit colour of a sample of straight colour rgb (0..1), gradient g [per mm],
// towards-light L and towards-viewer V (unit), in 0..1.
inline glm::vec3 shadeSample(glm::vec3 rgb, glm::dvec3 g, const Material& m, glm::dvec3 L, glm::dvec3 V) noexcept {
  const double len = glm::length(g);
  const double x = glm::clamp((len - kMinGradient) / kMinGradient, 0.0, 1.0);
  const double w = x * x * (3.0 - 2.0 * x);  // smoothstep(kMinGradient, 2 kMinGradient, len)
  if (w <= 0.0) return rgb;
  glm::dvec3 n = -g / len;
  if (glm::dot(n, V) < 0.0) n = -n;
  const double diff = glm::max(glm::dot(n, L), 0.0);
  const glm::dvec3 h = glm::normalize(L + V);
  const double spec = double(m.specular) * std::pow(glm::max(glm::dot(n, h), 0.0), double(m.shininess));
  const glm::dvec3 lit = glm::min(glm::dvec3(rgb) * (double(m.ambient) + double(m.diffuse) * diff) + spec, 1.0);
  return glm::vec3(glm::mix(glm::dvec3(rgb), lit, w));
}

}  // namespace microsim
