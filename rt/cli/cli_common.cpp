#include "rt/cli/cli_common.h"

#include <algorithm>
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
  cmd->add_option("--min-island-voxels", min_island_voxels,
                  "merge the labels' islands under this many voxels into the tissue around them (default 27; 0: keep them)")
      ->check(CLI::Range(size_t(0), size_t(1000000)));
  cmd->add_option("--window", window, "intensity window LO,HI mapped to 0..255 (default: identity for 8-bit data, else min..max)");
}

SourceOptions VolumeArgs::options() const {
  SourceOptions o;
  o.labels = labels;
  o.brain_mask = brain_mask;
  o.min_island_voxels = min_island_voxels;
  if (!tumour.empty()) o.tumour = parseSphere(tumour, "--tumour");
  if (!window.empty()) o.window = parseWindow(window, "--window");
  return o;
}

void addViewOptions(CLI::App* c, ViewArgs& v) {
  c->add_option("--projection", v.projection, "parallel or perspective (default perspective)");
  c->add_option("--azimuth", v.azimuth_deg, "degrees about +z from +x (default 30)");
  c->add_option("--elevation", v.elevation_deg, "degrees above the xy plane (default 25)");
  c->add_option("--distance", v.distance_mm, "eye distance from the volume centre [mm] (default: frame the volume)");
  c->add_option("--fov", v.fov_deg, "vertical field of view [degrees] (default 30)");
  c->add_option("--size", v.size, "WxH pixels (default 512x512)");
  c->add_option("--tf", v.tf, "transfer function JSON (default config/tf/default.json)");
  c->add_option("--hide", v.hide, "labels to hide, by name or number: skin,skull,...");
  c->add_option("--step", v.step_mm, "sample spacing along rays [mm] (default: smallest voxel spacing)");
  c->add_option("--atlas-borders", v.atlas_borders,
                "brick atlas slots: copied (a one-voxel border copied from the neighbours, default) or none (the "
                "brick alone, about half the texture; the shader reads the neighbours across faces)")
      ->check(CLI::IsMember({"copied", "none"}));
  c->add_option("--shading", v.shading, "gradient lighting (Blinn-Phong): on (default) or off");
  c->add_option("--light", v.light,
                "a directional light AZ,EL degrees right of and above the view direction (default: the microscope's "
                "coaxial light, at the eye)");
}

void addTextureBudgetOption(CLI::App* c, double& mb) {
  c->add_option("--texture-budget", mb,
                "texture the renderer may hold [MB] (default 1024, or the scenario's texture_budget_mb): a scan "
                "over it is drawn from a paged brick atlas that keeps the bricks the views reach and evicts by last use")
      ->check(CLI::Range(1.0, 1048576.0));
}

Llo loadOrEncode(const VolumeArgs& v, const LloParams& params, size_t spare_nodes, size_t spare_bricks) {
  const std::string& in = v.input;
  if (in.size() > 4 && in.compare(in.size() - 4, 4, ".llo") == 0) return loadLlo(in, spare_nodes, spare_bricks);
  return encodeLlo(loadVolume(in, v.options()), params, nullptr, spare_nodes, spare_bricks);
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

}  // namespace microsim::cli
