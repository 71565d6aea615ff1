#pragma once
// Test data: a scan finer than any shipped one, made from ch2 (the issue's "512^3 from
// ch2"): trilinear resampling onto a finer grid plus a little uniform noise, so that
// no brick is constant. Setup time; allocates the whole volume.
#include <cstdint>

#include "scene/volume.h"

namespace microsim::test {

// `dims` voxels of `spacing_mm` from ch2's corner; outside ch2 the field is 0 before
// the noise. Noise: integers in [-noise, noise] from a fixed seed, clamped to 0..255.
Volume resampled(const Volume& src, glm::ivec3 dims, double spacing_mm, int noise, uint32_t seed = 1);

}  // namespace microsim::test
