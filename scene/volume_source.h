#pragma once
// Resolves a volume argument as the command line names it: a NIfTI file, a DICOM
// folder or file, a raw volume with its JSON sidecar, or `phantom:SIZE`. Setup time.
#include <optional>
#include <string>

#include "scene/label_islands.h"
#include "scene/vessel.h"
#include "scene/volume.h"

namespace microsim {

struct TumourSpec {
  glm::dvec3 centre_mm{0.0};  // volume coordinates [mm]
  double radius_mm = 0.0;
};

struct SourceOptions {
  std::string labels;                     // label NIfTI on the same grid (optional)
  std::string brain_mask;                 // brain mask NIfTI: segment the head into tissues
  std::optional<IntensityWindow> window;  // overrides the default window
  std::optional<TumourSpec> tumour;       // inserted after labels
  std::optional<VesselSpec> vessel;       // inserted after the tumour, through brain only
  // The segmentation's islands under this many voxels merge into the tissue around them
  // (scene/label_islands.h), before the tumour and the vessel go in; 0: kept as read.
  size_t min_island_voxels = 0;
};

// islands: where given, what the cleaning merged.
Volume loadVolume(const std::string& spec, const SourceOptions& opts = {}, IslandStats* islands = nullptr);

// Parses "X,Y,Z,R" [mm]; throws InputError naming `what` when malformed.
TumourSpec parseSphere(const std::string& text, const std::string& what);

}  // namespace microsim
