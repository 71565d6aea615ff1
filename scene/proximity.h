#pragma once
// How near the tool tip is to a structure the trainee must spare (the vessel): the
// distance from a point to the nearest voxel still carrying one of the given labels,
// searched within a radius. Reads the LLO as it is now, so a cut-away part no longer
// counts. No allocation; O((2r/spacing)^3) label reads (about 1,000 for 5 mm at 1 mm),
// meant for the render thread once a frame.
#include <cstdint>
#include <glm/glm.hpp>

#include "scene/llo.h"

namespace microsim {

// Distance [mm] from p (volume coordinates, mm) to the nearest voxel centre whose label
// has its bit in `label_mask` (labelBit), less half a voxel (to the voxel's surface),
// clamped at 0; a negative value when none lies within max_mm.
double distanceToLabels(const Llo& llo, const glm::dvec3& p_mm, uint32_t label_mask, double max_mm) noexcept;

}  // namespace microsim
