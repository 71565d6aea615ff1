#include "rt/render_setup.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "scene/error.h"

#ifndef MICROSIM_CONFIG_DIR
#define MICROSIM_CONFIG_DIR "config"
#endif

namespace microsim {

std::string configPath(const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(fs::path("config") / relative, ec)) return (fs::path("config") / relative).string();
  return (fs::path(MICROSIM_CONFIG_DIR) / relative).string();
}

Camera makeCamera(const ViewArgs& a, const Llo::Meta& meta) {
  Projection p;
  if (a.projection == "perspective") p = Projection::kPerspective;
  else if (a.projection == "parallel") p = Projection::kParallel;
  else throw InputError("--projection", "'" + a.projection + "' is not parallel or perspective");
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(a.size);
  if (!(in >> w >> x >> h) || x != 'x' || w < 16 || h < 16 || w > 8192 || h > 8192)
    throw InputError("--size", "'" + a.size + "' is not WxH with 16..8192 pixels a side");
  if (!(a.fov_deg > 1.0 && a.fov_deg < 170.0)) throw InputError("--fov", "must be between 1 and 170 degrees");
  if (a.distance_mm < 0.0 || !std::isfinite(a.distance_mm)) throw InputError("--distance", "must be >= 0 mm");
  const glm::dvec3 extent = glm::dvec3(meta.dims) * meta.spacing_mm;
  const glm::dvec3 centre = extent * 0.5;
  const double radius = glm::length(extent) * 0.5;
  const double fit = radius / std::sin(glm::radians(a.fov_deg) * 0.5);
  const double dist = a.distance_mm > 0.0 ? a.distance_mm : (p == Projection::kPerspective ? fit : 2.0 * radius + 10.0);
  Camera c = Camera::orbit(p, centre, a.azimuth_deg, a.elevation_deg, dist, a.fov_deg, w, h, 2.0 * radius);
  return c;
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

}  // namespace microsim
