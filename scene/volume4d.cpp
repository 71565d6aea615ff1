#include "scene/volume4d.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "scene/error.h"
#include "scene/nifti_io.h"
#include "scene/phantom.h"
#include "scene/volume_source.h"
#include "scene/volume_window.h"

namespace microsim {
namespace fs = std::filesystem;

namespace {

struct Seg {
  glm::dvec3 a, b;
  double r;
  double s0;  // arclength at a (normalised units)
};

// The tree in normalised coordinates [-1, 1]^3: a trunk, the anastomosis, two branches.
std::vector<Seg> vesselTree() {
  std::vector<Seg> t;
  auto add = [&](glm::dvec3 a, glm::dvec3 b, double r, double s0) { t.push_back({a, b, r, s0}); };
  add({-0.85, 0.0, 0.0}, {-0.1, 0.0, 0.02}, 0.09, 0.0);                  // proximal vessel
  add({-0.1, 0.0, 0.02}, {0.1, 0.0, 0.0}, 0.075, 0.75);                 // the anastomosis (narrowed)
  add({0.1, 0.0, 0.0}, {0.5, 0.25, 0.1}, 0.08, 0.95);                   // distal vessel, branch 1
  add({0.5, 0.25, 0.1}, {0.85, 0.55, 0.2}, 0.06, 0.95 + 0.48);
  add({0.1, 0.0, 0.0}, {0.55, -0.3, -0.15}, 0.065, 0.95);               // branch 2
  add({0.55, -0.3, -0.15}, {0.8, -0.7, -0.2}, 0.05, 0.95 + 0.56);
  return t;
}

}  // namespace

Volume4D makeBolusPhantom(int size, int steps) {
  const std::string name = "bolus:" + std::to_string(size) + ":" + std::to_string(steps);
  if (size < 16 || size > 512 || (size & (size - 1)) != 0) throw InputError(name, "size must be a power of two in 16..512");
  if (steps < 2 || steps > 1024) throw InputError(name, "steps must be in 2..1024");
  const std::vector<Seg> tree = vesselTree();
  double max_s = 0.0;
  for (const Seg& s : tree) max_s = std::max(max_s, s.s0 + glm::length(s.b - s.a));
  Volume base;
  base.source = name;
  base.dims = glm::ivec3(size);
  base.spacing_mm = glm::dvec3(40.0 / size);  // a 40 mm field: a hand's digital vessels, magnified
  base.voxel_to_world = glm::dmat4(1.0);
  for (int a = 0; a < 3; ++a) base.voxel_to_world[a][a] = base.spacing_mm[a];
  const size_t n = base.voxelCount();
  base.samples.assign(n, 0);
  base.labels.assign(n, kLabelNone);
  // Per voxel: arclength of the vessel point it belongs to (< 0: not in a vessel).
  std::vector<float> arc(n, -1.0f);
  const double inv = 2.0 / size;
  for (int z = 0; z < size; ++z)
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const glm::dvec3 u = glm::dvec3(x + 0.5, y + 0.5, z + 0.5) * inv - 1.0;
        const size_t i = base.index(x, y, z);
        const uint32_t h = voxelHash(uint32_t(x), uint32_t(y), uint32_t(z), 11);
        const double tex = (double(h & 0xff) / 255.0 - 0.5) * 8.0;  // fixed-pattern noise
        const double tissue_r = glm::length(u * glm::dvec3(1.0, 1.3, 1.6));
        double value = 0.0;
        if (tissue_r < 1.0) {
          value = 70.0 + 10.0 * std::sin(u.x * 9.0) * std::cos(u.y * 7.0) + tex;  // soft tissue
          base.labels[i] = kLabelBrain;
        }
        for (const Seg& s : tree) {
          const glm::dvec3 ab = s.b - s.a;
          const double t = std::clamp(glm::dot(u - s.a, ab) / glm::dot(ab, ab), 0.0, 1.0);
          const double d = glm::length(u - (s.a + t * ab));
          if (d < s.r) {
            value = d > s.r * 0.75 ? 110.0 + tex : 45.0 + tex;  // wall, then unenhanced lumen
            base.labels[i] = kLabelVessel;
            if (d <= s.r * 0.75) arc[i] = float(s.s0 + t * glm::length(ab));
          }
        }
        base.samples[i] = uint8_t(std::clamp(std::lround(value), 0L, 255L));
      }
  Volume4D out;
  out.source = name;
  out.frame_seconds = 0.5;
  out.count = steps;
  auto shared = std::make_shared<std::pair<Volume, std::vector<float>>>(std::move(base), std::move(arc));
  out.frame = [shared, name, steps, max_s](int k) {
    const Volume& still = shared->first;
    const std::vector<float>& arclen = shared->second;
    const size_t count = still.voxelCount();
    Volume f = still;
    f.source = name + " frame " + std::to_string(k + 1);
    const double front = max_s * double(k) / double(steps - 1);
    for (size_t i = 0; i < count; ++i) {
      if (arclen[i] < 0.0f || double(arclen[i]) > front) continue;
      // Enhancement fades in over a short distance behind the front; flowing blood
      // adds a little temporal noise (a new draw each frame).
      const double behind = front - double(arclen[i]);
      const double enh = std::min(1.0, behind / 0.08);
      const uint32_t h = voxelHash(uint32_t(i), uint32_t(k), 0, 23);
      const double v = 45.0 + enh * 170.0 + (double(h & 0xff) / 255.0 - 0.5) * 6.0 * enh;
      f.samples[i] = uint8_t(std::clamp(std::lround(v), 0L, 255L));
    }
    return f;
  };
  return out;
}

Volume4D loadVolume4D(const std::string& spec, const IntensityWindow* window) {
  if (spec.rfind("bolus:", 0) == 0) {
    int size = 0, steps = 0;
    char tail = 0;
    if (std::sscanf(spec.c_str(), "bolus:%d:%d%c", &size, &steps, &tail) != 2)
      throw InputError(spec, "expected bolus:SIZE:STEPS");
    return makeBolusPhantom(size, steps);
  }
  std::error_code ec;
  if (!fs::exists(spec, ec)) throw InputError(spec, "no such file or folder");
  Volume4D out;
  out.source = spec;
  if (fs::is_directory(spec, ec)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(spec)) {
      const std::string p = e.path().string();
      if (p.ends_with(".nii") || p.ends_with(".nii.gz") || p.ends_with(".json")) files.push_back(p);
    }
    std::sort(files.begin(), files.end());
    if (files.size() < 2) throw InputError(spec, "a 4D folder needs at least two 3D volumes (.nii, .nii.gz, .json)");
    // One window for all frames: read the raw values first.
    auto raw = std::make_shared<std::vector<NiftiScalars>>();
    for (const std::string& f : files) {
      if (f.ends_with(".json")) throw InputError(f, "a 4D folder holds NIfTI volumes (.nii, .nii.gz)");
      raw->push_back(readNiftiScalars(f));
      if (raw->back().frames != 1) throw InputError(f, "is 4D; a 4D folder holds 3D volumes");
      if (raw->back().dims != raw->front().dims) throw InputError(f, "dimensions differ from the first volume's");
    }
    // One window for all frames.
    std::vector<float> all;
    bool integral = true;
    for (const NiftiScalars& r : *raw) {
      all.insert(all.end(), r.values.begin(), r.values.end());
      integral = integral && r.integral;
    }
    const IntensityWindow w = window ? *window : defaultWindow(all, integral);
    out.count = int(raw->size());
    out.frame = [raw, files, w](int k) {
      const NiftiScalars& r = (*raw)[size_t(k)];
      Volume v;
      v.source = files[size_t(k)];
      v.dims = r.dims;
      v.spacing_mm = r.spacing_mm;
      v.voxel_to_world = r.voxel_to_world;
      v.window = w;
      v.samples = applyWindow(r.values, w);
      return v;
    };
    return out;
  }
  auto s = std::make_shared<NiftiScalars>(readNiftiScalars(spec));
  if (s->frames < 2) throw InputError(spec, "has one frame; encode4d needs a 4D scan (or use encode)");
  const IntensityWindow w = window ? *window : defaultWindow(s->values, s->integral);
  out.frame_seconds = s->frame_seconds;
  out.count = s->frames;
  out.frame = [s, spec, w](int k) {
    const size_t per = size_t(s->dims.x) * size_t(s->dims.y) * size_t(s->dims.z);
    Volume v;
    v.source = spec + " frame " + std::to_string(k + 1);
    v.dims = s->dims;
    v.spacing_mm = s->spacing_mm;
    v.voxel_to_world = s->voxel_to_world;
    v.window = w;
    v.samples = applyWindow(std::span<const float>(s->values.data() + size_t(k) * per, per), w);
    return v;
  };
  return out;
}

}  // namespace microsim
