#pragma once
// Building a view from command-line style settings: camera orbit defaults that frame
// the volume, the transfer function with hidden labels, the default sample step.
// Shared by `microsim render`, `run` and `play`. Setup time.
#include <optional>
#include <string>

#include "render/atlas_borders.h"
#include "render/camera.h"
#include "render/transfer_function.h"
#include "rt/sim/config_dir.h"  // configPath, which the commands reach through here
#include "scene/llo.h"
#include "scene/volume.h"

namespace microsim {

struct ViewArgs {
  std::string projection = "perspective";
  double azimuth_deg = 30.0, elevation_deg = 25.0;
  double distance_mm = 0.0;  // 0: frame the whole volume
  double fov_deg = 30.0;
  std::string size = "512x512";
  std::string tf;            // empty: config/tf/default.json if present, else a grey ramp
  std::string hide;
  double step_mm = 0.0;      // 0: the smallest voxel spacing
  std::string atlas_borders = "copied";
  std::string shading = "on";  // gradient lighting: on or off
  std::string light;           // "AZ,EL" degrees from the view direction; empty: coaxial
};

Camera makeCamera(const ViewArgs& a, const Llo::Meta& meta);
// An orbit camera about `target` (the volume's centre when absent). At distance 0 it
// frames the whole volume: a perspective eye far enough for the bounding sphere to fill
// the field of view, a parallel one just outside the sphere.
Camera frameVolume(Projection p, const std::optional<glm::dvec3>& target, double azimuth_deg, double elevation_deg,
                   double distance_mm, double fov_deg, glm::ivec2 size, const Llo::Meta& meta);
// "WxH", 16..8192 pixels a side; an InputError naming `field` otherwise.
glm::ivec2 parseSize(const std::string& text, const std::string& field);
// "LO,HI" with HI > LO; an InputError naming `field` otherwise.
IntensityWindow parseWindow(const std::string& text, const std::string& field);
TransferFunction makeTransferFunction(const ViewArgs& a);
double stepMm(const ViewArgs& a, const Llo::Meta& meta);
// --shading and --light: coaxial lighting unless a direction is given; an InputError
// naming the option for anything else.
Lighting makeLighting(const ViewArgs& a);
// "copied" or "none" (render/brick_atlas.h); anything else is an InputError naming `field`.
AtlasBorders atlasBorders(const std::string& name, const std::string& field);

}  // namespace microsim
