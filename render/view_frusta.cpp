#include "render/view_frusta.h"

#include <span>

namespace microsim {

ViewFrusta::ViewFrusta(const Camera& cam, const FrameTarget& target) {
  // Gribb-Hartmann planes in world mm, from the view-projection matrix and each
  // rectangle's NDC bounds.
  const glm::dmat4 vp = cam.proj() * cam.view();
  const std::span<const ScreenRect> regions = target.regions();
  const ScreenRect whole{0, 0, target.width(), target.height()};
  count = regions.empty() ? 1 : regions.size();
  for (size_t f = 0; f < count; ++f) {
    const ScreenRect& r = regions.empty() ? whole : regions[f];
    const double lo_ndc[3] = {2.0 * r.x0 / target.width() - 1.0, 2.0 * r.y0 / target.height() - 1.0, -1.0};
    const double hi_ndc[3] = {2.0 * r.x1 / target.width() - 1.0, 2.0 * r.y1 / target.height() - 1.0, 1.0};
    for (int k = 0; k < 3; ++k) {
      const glm::dvec4 row(vp[0][k], vp[1][k], vp[2][k], vp[3][k]);
      const glm::dvec4 w(vp[0][3], vp[1][3], vp[2][3], vp[3][3]);
      planes[f][2 * k] = row - lo_ndc[k] * w;      // x_clip >= lo * w_clip
      planes[f][2 * k + 1] = hi_ndc[k] * w - row;  // x_clip <= hi * w_clip
    }
  }
}

bool ViewFrusta::meets(const glm::dvec3& lo, const glm::dvec3& hi) const noexcept {
  for (size_t f = 0; f < count; ++f) {
    bool inside = true;
    for (const glm::dvec4& pl : planes[f]) {
      // The box corner farthest along the plane's normal.
      const glm::dvec3 p(pl.x >= 0 ? hi.x : lo.x, pl.y >= 0 ? hi.y : lo.y, pl.z >= 0 ? hi.z : lo.z);
      if (pl.x * p.x + pl.y * p.y + pl.z * p.z + pl.w < 0) {
        inside = false;
        break;
      }
    }
    if (inside) return true;
  }
  return false;
}

}  // namespace microsim
