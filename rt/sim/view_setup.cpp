#include "rt/sim/view_setup.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "scene/error.h"

namespace microsim {

glm::ivec2 parseSize(const std::string& text, const std::string& field) {
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || x != 'x' || !(in >> std::ws).eof() || w < 16 || h < 16 || w > 8192 || h > 8192)
    throw InputError(field, "'" + text + "' is not WxH with 16..8192 pixels a side");
  return {w, h};
}

IntensityWindow parseWindow(const std::string& text, const std::string& field) {
  std::istringstream in(text);
  IntensityWindow w;
  char comma = 0;
  if (!(in >> w.lo >> comma >> w.hi) || comma != ',' || !(in >> std::ws).eof() || !(w.hi > w.lo))
    throw InputError(field, "'" + text + "' is not LO,HI with HI > LO");
  return w;
}

Camera frameVolume(Projection p, const std::optional<glm::dvec3>& target, double azimuth_deg, double elevation_deg,
                   double distance_mm, double fov_deg, glm::ivec2 size, const Llo::Meta& meta) {
  const glm::dvec3 extent = glm::dvec3(meta.dims) * meta.spacing_mm;
  const double radius = glm::length(extent) * 0.5;
  const double fit = radius / std::sin(glm::radians(fov_deg) * 0.5);
  const double dist = distance_mm > 0.0 ? distance_mm : (p == Projection::kPerspective ? fit : 2.0 * radius + 10.0);
  return Camera::orbit(p, target.value_or(extent * 0.5), azimuth_deg, elevation_deg, dist, fov_deg, size.x, size.y,
                       2.0 * radius);
}

Camera makeCamera(const ViewArgs& a, const Llo::Meta& meta) {
  Projection p;
  if (a.projection == "perspective") p = Projection::kPerspective;
  else if (a.projection == "parallel") p = Projection::kParallel;
  else throw InputError("--projection", "'" + a.projection + "' is not parallel or perspective");
  const glm::ivec2 size = parseSize(a.size, "--size");
  if (!(a.fov_deg > 1.0 && a.fov_deg < 170.0)) throw InputError("--fov", "must be between 1 and 170 degrees");
  if (a.distance_mm < 0.0 || !std::isfinite(a.distance_mm)) throw InputError("--distance", "must be >= 0 mm");
  return frameVolume(p, std::nullopt, a.azimuth_deg, a.elevation_deg, a.distance_mm, a.fov_deg, size, meta);
}

TransferFunction makeTransferFunction(const ViewArgs& a) {
  TransferFunction tf;
  if (!a.tf.empty()) tf = TransferFunction::load(a.tf);
  else if (std::filesystem::exists(configPath("tf/default.json"))) tf = TransferFunction::load(configPath("tf/default.json"));
  if (!a.hide.empty()) tf.hide(a.hide);
  return tf;
}

AtlasBorders atlasBorders(const std::string& name, const std::string& field) {
  if (const auto b = atlasBordersNamed(name)) return *b;
  throw InputError(field, "'" + name + "' is not an atlas border kind (copied or none)");
}

double stepMm(const ViewArgs& a, const Llo::Meta& meta) {
  if (a.step_mm < 0.0 || !std::isfinite(a.step_mm)) throw InputError("--step", "must be > 0 mm");
  const double smallest = std::min(meta.spacing_mm.x, std::min(meta.spacing_mm.y, meta.spacing_mm.z));
  return a.step_mm > 0.0 ? a.step_mm : smallest;
}

Lighting makeLighting(const ViewArgs& a) {
  if (a.shading != "on" && a.shading != "off") throw InputError("--shading", "'" + a.shading + "' is not on or off");
  Lighting l = a.light.empty() ? Lighting{} : directionalLight(a.light, "--light");
  l.on = a.shading == "on";
  return l;
}

}  // namespace microsim
