#include "render/level_of_detail.h"

#include <algorithm>
#include <cmath>

namespace microsim {

double pixelWidthMm(const Camera& cam, double t_mm) noexcept {
  return cam.projection == Projection::kPerspective
             ? std::max(t_mm, 0.0) * 2.0 * std::tan(glm::radians(cam.fov_deg) * 0.5) / cam.height
             : cam.ortho_height_mm / cam.height;
}

int rayLevel(const Camera& cam, double t_mm, double voxel_mm, int detail_level, int max_level) noexcept {
  const double ratio = pixelWidthMm(cam, t_mm) / (2.0 * voxel_mm);
  const int by_footprint = ratio >= 1.0 ? int(std::floor(std::log2(ratio))) : 0;
  return std::clamp(std::max(by_footprint, detail_level), 0, max_level);
}

int coarsestLevelInView(const Camera& cam, const glm::dvec3& lo, const glm::dvec3& hi, double voxel_mm,
                        int detail_level, int max_level) noexcept {
  double far = 0.0;
  const glm::dvec3 fwd = cam.forward();
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
    // A ray's t is its distance from the eye (perspective) or along the view (parallel).
    far = std::max(far, cam.projection == Projection::kPerspective ? glm::length(p - cam.eye) : glm::dot(p - cam.eye, fwd));
  }
  return rayLevel(cam, far, voxel_mm, detail_level, max_level);
}

}  // namespace microsim
