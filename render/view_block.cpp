#include "render/view_block.h"

#include <cmath>

#include "render/shaders/bindings.h"

namespace microsim {

ViewBlockData viewBlockOf(const Camera& cam, double step_mm, glm::dvec3 spacing_mm, int w, int h, const Lighting& light) noexcept {
  const glm::dvec3 f = cam.forward();
  const glm::dvec3 r = glm::normalize(glm::cross(f, cam.up));
  ViewBlockData d{};
  d.view_proj = glm::mat4(cam.proj() * cam.view());
  d.eye = glm::vec3(cam.eye);
  d.right = glm::vec3(r);
  d.up = glm::vec3(glm::cross(r, f));
  d.forward = glm::vec3(f);
  d.tan_half_fov = float(std::tan(glm::radians(cam.fov_deg) * 0.5));
  d.aspect = float(cam.width) / float(cam.height);
  d.ortho_half_h = float(cam.ortho_height_mm * 0.5);
  d.near_mm = float(cam.nearPlane());
  d.spacing_mm = glm::vec3(spacing_mm);
  d.step_mm = float(step_mm);
  d.perspective = cam.projection == Projection::kPerspective ? 1 : 0;
  d.viewport = glm::vec2(float(w), float(h));
  if (light.on) {
    d.light = glm::vec3(light.towardsLight(cam));
    d.coaxial = light.coaxial ? 1 : 0;
  }
  return d;
}

}  // namespace microsim
