#pragma once
// The view: parallel or perspective, orbiting the volume's centre. World space is
// the volume's own frame in mm (voxel index * spacing, origin at the first voxel's
// corner). Plain data; no GL.
#include <glm/glm.hpp>

namespace microsim {

enum class Projection { kParallel, kPerspective };

struct Camera {
  Projection projection = Projection::kPerspective;
  glm::dvec3 eye{0.0}, target{0.0}, up{0.0, 0.0, 1.0};  // [mm]
  double fov_deg = 30.0;         // perspective: vertical field of view
  double ortho_height_mm = 200;  // parallel: visible height
  double near_mm = 0.5;          // perspective near plane (parallel: the eye plane, 0)
  double far_mm = 4000.0;
  int width = 512, height = 512;

  // Orbit: azimuth about +z from +x, elevation above the xy plane [degrees].
  static Camera orbit(Projection p, glm::dvec3 target, double azimuth_deg, double elevation_deg, double distance_mm,
                      double fov_deg, int width, int height, double ortho_height_mm);

  glm::dvec3 forward() const noexcept { return glm::normalize(target - eye); }
  glm::dmat4 view() const noexcept;
  glm::dmat4 proj() const noexcept;
  double nearPlane() const noexcept { return projection == Projection::kPerspective ? near_mm : 0.0; }

  // The ray through the centre of pixel (px, py), row 0 at the top. `dir` is unit
  // length; samples lie at origin + dir * t. For perspective the origin is the eye;
  // for parallel it is on the eye plane.
  void ray(double px, double py, glm::dvec3& origin, glm::dvec3& dir) const noexcept;
  // Smallest t the view shows along a ray (the near plane).
  double tNear(const glm::dvec3& dir) const noexcept;
};

}  // namespace microsim
