#include "scene/vessel.h"

#include <algorithm>
#include <cmath>

#include "scene/error.h"

namespace microsim {
namespace {

// Centripetal-free (uniform) Catmull-Rom between p1 and p2, with p0 and p3 beside them.
glm::dvec3 catmullRom(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2, const glm::dvec3& p3,
                      double t) {
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * ((2.0 * p1) + (-p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
}

}  // namespace

std::vector<glm::dvec3> vesselCentreline(const VesselSpec& s, double step_mm) {
  std::vector<glm::dvec3> out;
  const std::vector<glm::dvec3>& p = s.path_mm;
  if (p.size() < 2) return out;
  const size_t n = p.size();
  for (size_t k = 0; k + 1 < n; ++k) {
    // The ends repeat themselves as their outer neighbours.
    const glm::dvec3& p0 = p[k == 0 ? 0 : k - 1];
    const glm::dvec3& p3 = p[std::min(n - 1, k + 2)];
    const double chord = glm::length(p[k + 1] - p[k]);
    const int steps = std::max(1, int(std::ceil(2.0 * chord / step_mm)));  // the curve is at most ~2x its chord
    for (int i = 0; i < steps; ++i) out.push_back(catmullRom(p0, p[k], p[k + 1], p3, double(i) / steps));
  }
  out.push_back(p.back());
  return out;
}

size_t insertVessel(Volume& v, const VesselSpec& s) {
  if (s.path_mm.size() < 2) throw InputError(v.source, "a vessel needs at least two path points");
  if (!(s.radius_mm >= 0.2 && s.radius_mm <= 10.0)) throw InputError(v.source, "vessel radius must be in 0.2..10 mm");
  if (v.labels.empty()) throw InputError(v.source, "a vessel needs a labelled volume (labels or brain_mask)");
  const double r = s.radius_mm, r2 = r * r;
  const glm::dvec3 sp = v.spacing_mm;
  const double min_sp = std::min({sp.x, sp.y, sp.z});
  std::vector<uint8_t> inside(v.voxelCount(), 0);
  for (const glm::dvec3& c : vesselCentreline(s, 0.25 * std::min(min_sp, r))) {
    const glm::ivec3 lo = glm::max(glm::ivec3(glm::floor((c - r) / sp - 0.5)), glm::ivec3(0));
    const glm::ivec3 hi = glm::min(glm::ivec3(glm::ceil((c + r) / sp - 0.5)), v.dims - 1);
    for (int z = lo.z; z <= hi.z; ++z)
      for (int y = lo.y; y <= hi.y; ++y)
        for (int x = lo.x; x <= hi.x; ++x) {
          const glm::dvec3 d = (glm::dvec3(x, y, z) + 0.5) * sp - c;
          if (glm::dot(d, d) <= r2) inside[v.index(x, y, z)] = 1;
        }
  }
  size_t count = 0;
  for (size_t i = 0; i < inside.size(); ++i) {
    if (!inside[i] || (v.labels[i] != kLabelBrain && v.labels[i] != kLabelCsf)) continue;
    v.labels[i] = kLabelVessel;
    v.samples[i] = s.intensity;
    ++count;
  }
  return count;
}

}  // namespace microsim
