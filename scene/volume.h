#pragma once
// A scalar volume on a regular grid, stored as 8-bit samples, with an optional label
// volume (segmentation) on the same grid. Setup-time type: constructing and filling
// it allocates. Voxel (i, j, k) covers [i, i+1) x [j, j+1) x [k, k+1) in voxel units;
// its centre is at (i + 0.5, j + 0.5, k + 0.5).
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace microsim {

// Tissue labels of the craniotomy scenario. Real atlases may use other values; the
// tissue table in config/ maps any label to its properties.
enum Label : uint8_t {
  kLabelNone = 0,
  kLabelSkin = 1,
  kLabelSkull = 2,
  kLabelCsf = 3,
  kLabelBrain = 4,
  kLabelVessel = 5,
  kLabelTumour = 6,
};

// How raw intensities were mapped to the stored 8-bit samples:
// sample = clamp(round((value - lo) / (hi - lo) * 255), 0, 255), value after scl_slope/inter.
struct IntensityWindow {
  double lo = 0.0;
  double hi = 255.0;
  bool identity() const noexcept { return lo == 0.0 && hi == 255.0; }
};

struct Volume {
  glm::ivec3 dims{0};                 // real extent [voxels]
  glm::dvec3 spacing_mm{1.0};         // physical voxel size [mm]
  glm::dmat4 voxel_to_world{1.0};     // voxel index -> scanner coordinates [mm] (sform/qform)
  IntensityWindow window;             // raw -> sample mapping used when reading
  std::vector<uint8_t> samples;       // x fastest, then y, then z
  std::vector<uint8_t> labels;        // empty, or one label per voxel
  std::string source;                 // where it came from, for messages

  size_t voxelCount() const noexcept { return size_t(dims.x) * size_t(dims.y) * size_t(dims.z); }
  size_t index(int x, int y, int z) const noexcept {
    return (size_t(z) * size_t(dims.y) + size_t(y)) * size_t(dims.x) + size_t(x);
  }
  bool hasLabels() const noexcept { return !labels.empty(); }
  glm::dvec3 extentMm() const noexcept { return glm::dvec3(dims) * spacing_mm; }
};

// Smallest n with 2^n >= every dimension: the LLO's padded cube edge is 2^n.
int paddedLog2(glm::ivec3 dims) noexcept;

// Throws InputError (naming v.source) when sizes are inconsistent or out of range.
void validateVolume(const Volume& v);

}  // namespace microsim
