#include "scene/contact.h"

#include <algorithm>
#include <cmath>

namespace microsim {

bool ProxyContact::solid(glm::dvec3 p, uint8_t* label_out) const noexcept {
  const glm::dvec3 v = p / llo_.meta().spacing_mm;
  const int x = int(std::floor(v.x)), y = int(std::floor(v.y)), z = int(std::floor(v.z));
  const uint8_t label = llo_.labelAt(x, y, z);
  if (label_out) *label_out = label;
  return tissues_[label].solid() && llo_.sampleAt(x, y, z) > 0;
}

glm::dvec3 ProxyContact::normalAt(glm::dvec3 p, glm::dvec3 fallback) const noexcept {
  const glm::vec3 v(p / llo_.meta().spacing_mm);
  const glm::vec3 g(llo_.sampleTrilinear(v + glm::vec3(1, 0, 0)) - llo_.sampleTrilinear(v - glm::vec3(1, 0, 0)),
                    llo_.sampleTrilinear(v + glm::vec3(0, 1, 0)) - llo_.sampleTrilinear(v - glm::vec3(0, 1, 0)),
                    llo_.sampleTrilinear(v + glm::vec3(0, 0, 1)) - llo_.sampleTrilinear(v - glm::vec3(0, 0, 1)));
  const double len = glm::length(glm::dvec3(g));
  // Outward: from dense tissue towards less dense.
  return len > 1e-6 ? -glm::dvec3(g) / len : fallback;
}

ContactResult ProxyContact::update(glm::dvec3 device, glm::dvec3 velocity) noexcept {
  ContactResult r;
  const glm::dvec3 sp = llo_.meta().spacing_mm;
  const double h = 0.25 * std::min(sp.x, std::min(sp.y, sp.z));
  uint8_t blocked_label = 0;
  bool blocked = false;
  for (int step = 0; step < p_.max_substeps; ++step) {
    glm::dvec3 m = device - proxy_;
    const double dist = glm::length(m);
    if (dist < 1e-9) break;
    glm::dvec3 cand = proxy_ + m * (std::min(h, dist) / dist);
    uint8_t label = 0;
    if (!solid(cand, &label)) {
      proxy_ = cand;
      continue;
    }
    blocked = true;
    blocked_label = label;
    // Slide: drop the part of the motion that goes into the surface.
    const glm::dvec3 n = normalAt(cand, -m / dist);
    const double into = glm::dot(m, n);
    if (into >= 0.0) break;  // moving away already; the surface holds
    const glm::dvec3 t = m - into * n;
    const double tl = glm::length(t);
    if (tl < 1e-6) break;
    cand = proxy_ + t * (std::min(h, tl) / tl);
    if (solid(cand)) break;
    proxy_ = cand;
  }
  r.proxy_mm = proxy_;
  r.label = blocked_label;
  const glm::dvec3 stretch = proxy_ - device;
  r.in_contact = blocked || glm::length(stretch) > 1e-6;
  if (r.in_contact && glm::length(stretch) > 1e-9) {
    const TissueProps& t = tissues_[blocked ? blocked_label : llo_.labelAt(int(device.x / sp.x), int(device.y / sp.y), int(device.z / sp.z))];
    const double k = std::min(t.stiffness_n_per_mm, p_.max_stiffness_n_per_mm);
    glm::dvec3 f = k * stretch;
    // Damping along the penetration direction only, so that sliding stays free.
    const glm::dvec3 dir = stretch / glm::length(stretch);
    f -= t.damping_n_s_per_mm * glm::dot(velocity, dir) * dir;
    if (!std::isfinite(f.x + f.y + f.z)) f = glm::dvec3(0.0);
    r.force_n = f;
  }
  return r;
}

}  // namespace microsim
