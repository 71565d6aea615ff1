#include "scene/volume.h"

#include "scene/error.h"

namespace microsim {

int paddedLog2(glm::ivec3 dims) noexcept {
  const int m = std::max(dims.x, std::max(dims.y, dims.z));
  int n = 0;
  while ((1 << n) < m) ++n;
  return n;
}

void validateVolume(const Volume& v) {
  constexpr int kMaxEdge = 1 << 12;  // 4096 voxels per side
  for (int a = 0; a < 3; ++a) {
    if (v.dims[a] < 1 || v.dims[a] > kMaxEdge)
      throw InputError(v.source, "dimension " + std::to_string(a) + " is " + std::to_string(v.dims[a]) +
                                     " (must be 1.." + std::to_string(kMaxEdge) + ")");
    if (!(v.spacing_mm[a] > 0.0) || !(v.spacing_mm[a] < 1e4))
      throw InputError(v.source, "voxel spacing on axis " + std::to_string(a) + " is " +
                                     std::to_string(v.spacing_mm[a]) + " mm (must be positive)");
  }
  if (v.samples.size() != v.voxelCount()) throw InputError(v.source, "sample count does not match dimensions");
  if (!v.labels.empty() && v.labels.size() != v.voxelCount())
    throw InputError(v.source, "label volume size does not match the intensity volume");
}

}  // namespace microsim
