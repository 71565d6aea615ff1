#pragma once
// Resolves a volume argument as the command line names it: a NIfTI file, a DICOM
// folder or file, a raw volume with its JSON sidecar, or `phantom:SIZE`. Setup time.
#include <optional>
#include <string>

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
};

Volume loadVolume(const std::string& spec, const SourceOptions& opts = {});

// Parses "X,Y,Z,R" [mm]; throws InputError naming `what` when malformed.
TumourSpec parseSphere(const std::string& text, const std::string& what);

}  // namespace microsim
