// microsim encode / decode / info.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "rt/cli/cli_common.h"
#include "rt/cli/progress.h"
#include "scene/llo_encode.h"
#include "scene/llo_file.h"
#include "scene/nifti_io.h"

namespace microsim::cli {
namespace {

struct EncodeArgs {
  VolumeArgs vol;
  std::string out;
  LloParams params;
  bool json = false, quiet = false;
};

struct Errors {
  double rmse = 0.0;
  int max_abs = 0;
};

Errors compare(const Volume& a, const Volume& b) {
  double se = 0.0;
  int mx = 0;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    const int d = int(a.samples[i]) - int(b.samples[i]);
    se += double(d) * d;
    mx = std::max(mx, std::abs(d));
  }
  return {std::sqrt(se / double(std::max<size_t>(1, a.samples.size()))), mx};
}

std::string dimsText(glm::ivec3 d) {
  return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z);
}

nlohmann::json metaJson(const Llo::Meta& m, uint64_t nodes, uint64_t bricks) {
  const int e = 1 << m.tree_log2;
  return {{"dims", {m.dims.x, m.dims.y, m.dims.z}},
          {"padded_dims", {e, e, e}},
          {"spacing_mm", {m.spacing_mm.x, m.spacing_mm.y, m.spacing_mm.z}},
          {"min_edge", m.params.min_edge},
          {"variance", m.params.variance},
          {"threshold", m.params.threshold},
          {"window", {m.window.lo, m.window.hi}},
          {"nodes", nodes},
          {"voxel_leaves", bricks}};
}

}  // namespace

void addEncodeCommands(CLI::App& app, Runner& run) {
  auto enc = std::make_shared<EncodeArgs>();
  CLI::App* e = app.add_subcommand("encode", "encode a volume as a Linear Level Octree (.llo)");
  enc->vol.add(e);
  e->add_option("-o,--output", enc->out, "output .llo file")->required();
  e->add_option("--min-edge", enc->params.min_edge, "minimum leaf edge 2^l [voxels] (default 8)");
  e->add_option("--variance", enc->params.variance, "ν: mean-leaf error bound (mean squared, in sample units^2; default 0: exact)");
  e->add_option("--threshold", enc->params.threshold, "samples <= T with label 0 are transparent and not stored (-1 keeps all; default 0)");
  e->add_flag("--json", enc->json, "print statistics as one JSON object");
  e->add_flag("--quiet", enc->quiet, "no progress line");
  e->callback([&run, enc] {
    run = [enc] {
      // Percent of the whole job: reading is the first fifth, the octree the next
      // three, writing and the round-trip check the last.
      Progress progress("encode " + enc->vol.input, 100, "%", progressMode(enc->quiet, enc->json));
      progress.update(0, "reading the volume");
      const auto t_load = std::chrono::steady_clock::now();
      const Volume v = loadVolume(enc->vol.input, enc->vol.options());
      const double load_ms = msSince(t_load);
      EncodeCounts counts;
      const auto t0 = std::chrono::steady_clock::now();
      const Llo llo = encodeLlo(v, enc->params, &counts, 0, 0, [&](double f) {
        progress.update(20.0 + 60.0 * f, "building the octree of " + dimsText(v.dims) + " voxels");
      });
      const double encode_ms = msSince(t0);
      progress.update(80.0, "writing " + enc->out);
      writeLlo(enc->out, llo);
      progress.update(90.0, "checking the round trip");
      const Errors err = compare(v, llo.decode());
      progress.finish(100.0, "written to " + enc->out);
      const size_t llo_bytes = readLloInfo(enc->out).file_bytes;
      const int pe = llo.treeEdge();
      nlohmann::json j = {{"input", enc->vol.input},
                          {"output", enc->out},
                          {"dims", {v.dims.x, v.dims.y, v.dims.z}},
                          {"padded_dims", {pe, pe, pe}},
                          {"spacing_mm", {v.spacing_mm.x, v.spacing_mm.y, v.spacing_mm.z}},
                          {"nodes", counts.nodes},
                          {"voxel_leaves", counts.voxel_leaves},
                          {"mean_leaves", counts.mean_leaves},
                          {"white_dropped", counts.white_dropped},
                          {"llo_bytes", llo_bytes},
                          {"raw_bytes", v.voxelCount()},
                          {"load_ms", load_ms},
                          {"encode_ms", encode_ms},
                          {"rmse", err.rmse},
                          {"max_abs_error", err.max_abs}};
      if (enc->json) {
        std::printf("%s\n", j.dump().c_str());
      } else {
        std::printf("%s: %s voxels (padded to %d^3), %zu nodes: %zu voxel leaves, %zu mean leaves, %zu white octants dropped\n",
                    enc->out.c_str(), dimsText(v.dims).c_str(), pe, counts.nodes, counts.voxel_leaves,
                    counts.mean_leaves, counts.white_dropped);
        std::printf("  %zu bytes (%.1f%% of %zu raw), encoded in %.1f ms, rmse %.3f, max error %d\n", llo_bytes,
                    100.0 * double(llo_bytes) / double(v.voxelCount()), v.voxelCount(), encode_ms, err.rmse, err.max_abs);
      }
      return kExitOk;
    };
  });

  auto dec_in = std::make_shared<std::string>();
  auto dec_out = std::make_shared<std::string>();
  CLI::App* d = app.add_subcommand("decode", "reconstruct a volume from an .llo file (original extent, spacing, orientation)");
  d->add_option("IN", *dec_in, "input .llo")->required();
  d->add_option("-o,--output", *dec_out, "output .nii or .nii.gz")->required();
  d->callback([&run, dec_in, dec_out] {
    run = [dec_in, dec_out] {
      const Llo llo = loadLlo(*dec_in);
      writeNifti(*dec_out, llo.decode());
      return kExitOk;
    };
  });

  auto info_in = std::make_shared<std::string>();
  auto info_json = std::make_shared<bool>(false);
  CLI::App* i = app.add_subcommand("info", "print an .llo file's header (checks every checksum)");
  i->add_option("IN", *info_in, "input .llo")->required();
  i->add_flag("--json", *info_json, "print as JSON");
  i->callback([&run, info_in, info_json] {
    run = [info_in, info_json] {
      const Llo llo = loadLlo(*info_in);  // full load: verifies every section, not just the header
      const LloInfo info = readLloInfo(*info_in);
      nlohmann::json j = metaJson(info.meta, info.nodes, info.bricks);
      j["file"] = *info_in;
      j["version"] = info.version;
      j["llo_bytes"] = info.file_bytes;
      j["stored_bytes"] = llo.storedBytes();
      if (*info_json) std::printf("%s\n", j.dump().c_str());
      else std::printf("%s", j.dump(2).append("\n").c_str());
      return kExitOk;
    };
  });
}

}  // namespace microsim::cli
