#pragma once
// DICOM series through GDCM. Setup time: reads whole files, allocates, throws
// InputError naming the folder or file.
#include <string>

#include "scene/volume.h"

namespace microsim {

// Reads a folder of single-frame slices (sorted by Image Position Patient along the
// slice normal) or a single (possibly multi-frame) DICOM file. Rescale Slope and
// Intercept are applied before windowing.
Volume readDicom(const std::string& path, const IntensityWindow* window = nullptr);

}  // namespace microsim
