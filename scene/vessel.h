#pragma once
// A critical structure the trainee must spare: a blood vessel, a tube of radius_mm
// around a smooth curve (a Catmull-Rom spline through the scenario's control points,
// passing through each). Setup time; allocates.
#include <vector>

#include "scene/volume.h"

namespace microsim {

struct VesselSpec {
  std::vector<glm::dvec3> path_mm;  // control points, volume coordinates [mm]; at least 2
  double radius_mm = 1.5;
  uint8_t intensity = 215;          // bright, as contrast-filled vessels are in T1
};

// The curve through spec.path_mm, a point every step_mm or closer (the ends included).
std::vector<glm::dvec3> vesselCentreline(const VesselSpec& spec, double step_mm);

// Labels kLabelVessel, with spec.intensity, every voxel whose centre lies within
// radius_mm of the curve and which is soft tissue inside the skull (brain or CSF):
// the vessel runs through the brain, never through bone, skin or the tumour. The
// volume must have labels. Returns the voxels labelled. Throws InputError for a
// spec with fewer than two points or a radius outside 0.2..10 mm.
size_t insertVessel(Volume& v, const VesselSpec& spec);

}  // namespace microsim
