#include "rt/cli_common.h"

#include <sstream>

#include "scene/error.h"
#include "scene/llo_encode.h"
#include "scene/llo_file.h"

namespace microsim::cli {

void VolumeArgs::add(CLI::App* cmd) {
  cmd->add_option("IN", input, "volume: .llo, .nii/.nii.gz, DICOM folder or .dcm, .raw/.json, phantom:SIZE")->required();
  cmd->add_option("--labels", labels, "label volume (NIfTI) on the same grid");
  cmd->add_option("--brain-mask", brain_mask, "brain mask (NIfTI, non-zero in brain): label the head's tissues");
  cmd->add_option("--tumour", tumour, "insert a tumour sphere X,Y,Z,R [mm, volume coordinates]");
  cmd->add_option("--window", window, "intensity window LO,HI mapped to 0..255 (default: identity for 8-bit data, else min..max)");
}

SourceOptions VolumeArgs::options() const {
  SourceOptions o;
  o.labels = labels;
  o.brain_mask = brain_mask;
  if (!tumour.empty()) o.tumour = parseSphere(tumour, "--tumour");
  if (!window.empty()) {
    std::istringstream in(window);
    IntensityWindow w;
    char comma = 0;
    if (!(in >> w.lo >> comma >> w.hi) || comma != ',' || !(w.hi > w.lo))
      throw InputError("--window", "'" + window + "' is not LO,HI with HI > LO");
    o.window = w;
  }
  return o;
}

Llo loadOrEncode(const VolumeArgs& v, const LloParams& params, size_t spare_nodes, size_t spare_bricks) {
  const std::string& in = v.input;
  if (in.size() > 4 && in.compare(in.size() - 4, 4, ".llo") == 0) return loadLlo(in, spare_nodes, spare_bricks);
  return encodeLlo(loadVolume(in, v.options()), params, nullptr, spare_nodes, spare_bricks);
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace microsim::cli
