#include "render/camera.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace microsim {

Camera Camera::orbit(Projection p, glm::dvec3 target, double az, double el, double dist, double fov, int w, int h,
                     double ortho_h) {
  Camera c;
  c.projection = p;
  c.target = target;
  const double a = glm::radians(az), e = glm::radians(el);
  const glm::dvec3 dir(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  c.eye = target + dir * dist;
  // Looking straight down or up: pick another up vector.
  c.up = std::abs(dir.z) > 0.999 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
  c.fov_deg = fov;
  c.width = w;
  c.height = h;
  c.ortho_height_mm = ortho_h;
  c.far_mm = dist + 4000.0;
  return c;
}

glm::dmat4 Camera::view() const noexcept { return glm::lookAt(eye, target, up); }

glm::dmat4 Camera::proj() const noexcept {
  const double aspect = double(width) / double(height);
  if (projection == Projection::kPerspective) return glm::perspective(glm::radians(fov_deg), aspect, near_mm, far_mm);
  const double hh = ortho_height_mm * 0.5, hw = hh * aspect;
  return glm::ortho(-hw, hw, -hh, hh, 0.0, far_mm);
}

void Camera::ray(double px, double py, glm::dvec3& origin, glm::dvec3& dir) const noexcept {
  const glm::dvec3 f = forward();
  const glm::dvec3 r = glm::normalize(glm::cross(f, up));
  const glm::dvec3 u = glm::cross(r, f);
  const double aspect = double(width) / double(height);
  const double nx = (2.0 * (px + 0.5) / width - 1.0), ny = (1.0 - 2.0 * (py + 0.5) / height);
  if (projection == Projection::kPerspective) {
    const double th = std::tan(glm::radians(fov_deg) * 0.5);
    origin = eye;
    dir = glm::normalize(f + r * (nx * th * aspect) + u * (ny * th));
  } else {
    const double hh = ortho_height_mm * 0.5;
    origin = eye + r * (nx * hh * aspect) + u * (ny * hh);
    dir = f;
  }
}

double Camera::tNear(const glm::dvec3& dir) const noexcept {
  if (projection != Projection::kPerspective) return 0.0;
  return near_mm / glm::dot(dir, forward());
}

}  // namespace microsim
