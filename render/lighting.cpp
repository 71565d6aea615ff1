#include "render/lighting.h"

#include <cmath>
#include <cstdio>

#include "scene/error.h"

namespace microsim {

glm::dvec3 Lighting::towardsLight(const Camera& cam) const noexcept {
  const glm::dvec3 f = cam.forward();
  const glm::dvec3 r = glm::normalize(glm::cross(f, cam.up));
  const glm::dvec3 u = glm::cross(r, f);
  const double az = glm::radians(azimuth_deg), el = glm::radians(elevation_deg);
  // From the eye's side (-f), turned right by the azimuth and up by the elevation.
  return glm::normalize(std::cos(el) * (std::cos(az) * -f + std::sin(az) * r) + std::sin(el) * u);
}

Lighting directionalLight(const std::string& text, const std::string& field) {
  double az = 0, el = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf%c", &az, &el, &tail) != 2)
    throw InputError(field, "'" + text + "' is not AZ,EL in degrees (for example 30,20)");
  if (!(az >= -180.0 && az <= 180.0) || !(el >= -90.0 && el <= 90.0))
    throw InputError(field, "'" + text + "': azimuth must be in -180..180 and elevation in -90..90 degrees");
  Lighting l;
  l.on = true;
  l.coaxial = false;
  l.azimuth_deg = az;
  l.elevation_deg = el;
  return l;
}

}  // namespace microsim
