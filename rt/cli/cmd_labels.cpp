// microsim labels: the scenario's label volume as NIfTI on the scan's grid, with a
// table of label names (ITK-SNAP's label description format, which 3D Slicer and
// ITK-SNAP read), so that the tissues can be checked in any viewer.
#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "render/transfer_function.h"
#include "rt/cli/cli_common.h"
#include "rt/sim/scenario.h"
#include "scene/error.h"
#include "scene/nifti_io.h"
#include "scene/tissue.h"

namespace microsim::cli {
namespace {

// OUT.nii.gz -> OUT.labels.txt (and OUT.nii -> OUT.labels.txt).
std::string tablePath(const std::string& out) {
  for (const char* ext : {".nii.gz", ".nii"}) {
    const std::string e = ext;
    if (out.size() > e.size() && out.compare(out.size() - e.size(), e.size(), e) == 0)
      return out.substr(0, out.size() - e.size()) + ".labels.txt";
  }
  return out + ".labels.txt";
}

struct LabelsArgs {
  std::string scenario, out;
  bool json = false;
};

}  // namespace

void addLabelsCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<LabelsArgs>();
  CLI::App* c = app.add_subcommand("labels", "write a scenario's label volume (skin, skull, CSF, brain, vessel, tumour) as NIfTI");
  c->add_option("scenario", a->scenario, "scenario JSON")->required();
  c->add_option("-o,--output", a->out, "output .nii or .nii.gz; the label names go beside it in OUT.labels.txt")
      ->required();
  c->add_flag("--json", a->json, "print the voxel count of each label as JSON");
  c->callback([&run, a] {
    run = [a] {
      const Scenario sc = loadScenario(a->scenario);
      if (sc.volume.size() > 4 && sc.volume.compare(sc.volume.size() - 4, 4, ".llo") == 0)
        throw InputError(a->scenario, "the scenario's volume is an .llo file: its labels are in the LLO, not on a scan grid");
      IslandStats merged;
      Volume v = loadVolume(sc.volume, sc.source, &merged);
      if (v.labels.empty())
        throw InputError(a->scenario, "the scenario labels nothing: give the variant labels, a brain_mask or a tumour");
      const TissueTable tissues = sc.tissues.empty() ? TissueTable() : TissueTable::load(sc.tissues);
      const TransferFunction tf = TransferFunction::load(sc.microscope_tf.empty() ? sc.tf : sc.microscope_tf);
      std::array<size_t, 256> count{};
      for (uint8_t l : v.labels) ++count[l];
      v.samples = v.labels;  // the label numbers are the picture
      writeNifti(a->out, v);
      const std::string table = tablePath(a->out);
      std::ofstream t(table);
      t << "# microsim labels of " << sc.file << " on " << sc.volume << "\n"
        << "# ITK-SNAP label description: IDX R G B A VIS MSH \"LABEL\" (voxel counts in the comments)\n";
      // What the cleaning did, and what is left under its size (none, unless the tumour or
      // the vessel, drawn after it, left some).
      const size_t keep = std::max<size_t>(sc.source.min_island_voxels, 27);
      const std::vector<size_t> left = countLabelIslands(v.labels, v.dims, keep);
      nlohmann::json j = {{"output", a->out},
                          {"table", table},
                          {"volume", sc.volume},
                          {"labels", nlohmann::json::object()},
                          {"islands", {{"min_voxels", sc.source.min_island_voxels},
                                       {"merged_components", merged.components},
                                       {"merged_voxels", merged.voxels},
                                       {"left_under_" + std::to_string(keep), nlohmann::json::object()}}}};
      for (int l = 0; l < 256; ++l) {
        if (count[size_t(l)] == 0 && l != 0) continue;
        const uint8_t lb = uint8_t(l);
        const std::string name = tissues[lb].name.empty() ? tf.labelName(lb) : tissues[lb].name;
        const glm::vec4 col = tf.entry(TransferFunction::kIntensities - 1, lb);
        char line[160];
        std::snprintf(line, sizeof line, "%3d %3d %3d %3d %d %d %d \"%s\"  # %zu voxels\n", l, int(col.r * 255.0f + 0.5f),
                      int(col.g * 255.0f + 0.5f), int(col.b * 255.0f + 0.5f), l == 0 ? 0 : 1, l == 0 ? 0 : 1, 1,
                      name.c_str(), count[size_t(l)]);
        t << line;
        j["labels"][name] = {{"label", l}, {"voxels", count[size_t(l)]}};
        j["islands"]["left_under_" + std::to_string(keep)][name] = left[size_t(l)];
      }
      if (!t.flush()) throw std::runtime_error(table + ": cannot write");
      if (a->json) std::printf("%s\n", j.dump(2).c_str());
      else std::printf("%s: labels of %s on its %dx%dx%d grid; names in %s\n", a->out.c_str(), sc.volume.c_str(), v.dims.x,
                       v.dims.y, v.dims.z, table.c_str());
      return kExitOk;
    };
  });
}

}  // namespace microsim::cli
