#pragma once
// DICOM series through GDCM. Setup time: reads whole files, allocates, throws
// InputError naming the folder or file.
#include <string>

#include "scene/volume.h"

namespace microsim {

// Reads a folder of single-frame slices (sorted by Image Position Patient along the
// slice normal) or a single (possibly multi-frame) DICOM file. Rescale Slope and
// Intercept are applied before windowing. GDCM runs in a child process with a time
// limit (scene/isolated_read.h): a file that makes it abort (Debian's GDCM keeps its
// assertions), crash or hang (past limit_s seconds) is refused like any other bad file.
Volume readDicom(const std::string& path, const IntensityWindow* window = nullptr, int limit_s = 120);
// The same read in this process: for the child, and for tests of the reader itself.
Volume readDicomInThisProcess(const std::string& path, const IntensityWindow* window = nullptr);

}  // namespace microsim
