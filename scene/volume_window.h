#pragma once
// Maps raw scanner intensities to 8-bit samples. Setup time; allocates the output.
#include <optional>
#include <span>
#include <vector>

#include "scene/volume.h"

namespace microsim {

// The window used when none is given: for integer data already in 0..255 the
// identity (bit-exact); otherwise the data's own [min, max] after scaling.
IntensityWindow defaultWindow(std::span<const float> values, bool integral);

// Applies w to every value. NaN maps to 0.
std::vector<uint8_t> applyWindow(std::span<const float> values, IntensityWindow w);

}  // namespace microsim
