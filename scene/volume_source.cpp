#include "scene/volume_source.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "scene/dicom_reader.h"
#include "scene/error.h"
#include "scene/nifti_io.h"
#include "scene/phantom.h"
#include "scene/raw_reader.h"

namespace microsim {
namespace fs = std::filesystem;

namespace {
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int parseSize(const std::string& text, const std::string& spec) {
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) throw InputError(spec, "size '" + text + "' is not an integer");
  return v;
}
}  // namespace

TumourSpec parseSphere(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  double v[4];
  char comma;
  TumourSpec t;
  for (int i = 0; i < 4; ++i) {
    if (!(in >> v[i]) || !std::isfinite(v[i]) || (i < 3 && !(in >> comma && comma == ',')))
      throw InputError(what, "'" + text + "' is not X,Y,Z,R in mm");
  }
  std::string rest;
  if (in >> rest) throw InputError(what, "'" + text + "' has trailing characters");
  if (!(v[3] > 0)) throw InputError(what, "radius in '" + text + "' must be positive");
  t.centre_mm = {v[0], v[1], v[2]};
  t.radius_mm = v[3];
  return t;
}

Volume loadVolume(const std::string& spec, const SourceOptions& opts, IslandStats* islands) {
  const IntensityWindow* w = opts.window ? &*opts.window : nullptr;
  Volume v;
  if (spec.rfind("phantom:", 0) == 0) {
    v = makeCraniotomyPhantom(parseSize(spec.substr(8), spec));
  } else {
    std::error_code ec;
    if (!fs::exists(spec, ec)) throw InputError(spec, "no such file or folder");
    if (fs::is_directory(spec, ec) || endsWith(spec, ".dcm")) v = readDicom(spec, w);
    else if (endsWith(spec, ".nii") || endsWith(spec, ".nii.gz")) v = readNifti(spec, w);
    else if (endsWith(spec, ".json") || endsWith(spec, ".raw")) v = readRaw(spec, w);
    else throw InputError(spec, "unknown volume type (expected .nii, .nii.gz, a DICOM folder or .dcm, .raw/.json, or phantom:SIZE)");
  }
  if (!opts.labels.empty()) v.labels = readNiftiLabels(opts.labels, v.dims);
  if (!opts.brain_mask.empty()) segmentHead(v, readNiftiLabels(opts.brain_mask, v.dims));
  if (opts.min_island_voxels > 1 && !v.labels.empty()) {
    const IslandStats st = mergeLabelIslands(v.labels, v.dims, opts.min_island_voxels);
    if (islands) *islands = st;
  }
  if (opts.tumour) insertTumour(v, opts.tumour->centre_mm, opts.tumour->radius_mm);
  if (opts.vessel) insertVessel(v, *opts.vessel);
  return v;
}

}  // namespace microsim
