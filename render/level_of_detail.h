#pragma once
// Level of detail for the dense renderer: where a pixel covers several voxels (the
// supervisor's wide view, a scan seen whole), or where a scan is finer than its
// detail, a ray samples a coarser mip level of the scan (render/dense_volume.h) with
// steps of that level's voxel, so that the samples follow what the picture can show
// rather than the scan's grid.
//
// Each ray samples one level, chosen where it enters its first visible block (the
// nearest point it samples, so the finest its samples need):
// - by the pixel's footprint there: the coarsest level whose voxel is at most half
//   the pixel, so that the scan is still sampled at twice the picture's own rate
//   (level = floor(log2(pixel / (2 * voxel)))); `voxel` is level 0's widest side, as
//   a level halves every axis;
// - but never finer than the scan's detail level (DenseVolume::detailLevel()): the
//   coarsest level that gives back the scan within its tolerance. A scan resampled
//   finer than it was acquired holds nothing finer, so its rays step at the spacing
//   its detail has.
// The result is clamped to the levels held. ch2 (1 mm) seen whole at 512x512 (a pixel
// 0.58-0.68 mm) samples level 0; ch2 resampled to 0.5 mm samples level 1 there and in
// every view; the supervisor's view samples level 1 where its pixels pass 2 voxels.
// GLSL twin: rayLevel() in render/shaders/dense.frag. Plain math; any thread; no allocation.
#include <glm/glm.hpp>

#include "render/camera.h"

namespace microsim {

// A pixel's width [mm] at distance t_mm along a ray.
double pixelWidthMm(const Camera& cam, double t_mm) noexcept;
// The level a ray entering its first visible block at t_mm samples.
int rayLevel(const Camera& cam, double t_mm, double voxel_mm, int detail_level, int max_level) noexcept;
// The coarsest level any ray into the box [lo_mm, hi_mm] can sample: the level at the
// box's farthest corner.
int coarsestLevelInView(const Camera& cam, const glm::dvec3& lo_mm, const glm::dvec3& hi_mm, double voxel_mm,
                        int detail_level, int max_level) noexcept;

}  // namespace microsim
