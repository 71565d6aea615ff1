#include "tests/fine_head.h"

#include <algorithm>
#include <cmath>

namespace microsim::test {

Volume resampled(const Volume& src, glm::ivec3 dims, double spacing_mm, int noise, uint32_t seed) {
  Volume v;
  v.dims = dims;
  v.spacing_mm = glm::dvec3(spacing_mm);
  v.window = src.window;
  v.source = src.source + " resampled to " + std::to_string(spacing_mm) + " mm";
  v.samples.resize(v.voxelCount());
  const glm::dvec3 scale = glm::dvec3(spacing_mm) / src.spacing_mm;
  v.voxel_to_world = src.voxel_to_world;  // a fine voxel is `scale` source voxels
  for (int k = 0; k < 3; ++k) v.voxel_to_world[k] *= scale[k];
  const glm::ivec3 last = src.dims - 1;
  uint32_t state = seed ? seed : 1u;
  auto rnd = [&state] {  // xorshift32
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    return state;
  };
  auto at = [&src](int x, int y, int z) { return double(src.samples[src.index(x, y, z)]); };
  for (int z = 0; z < dims.z; ++z) {
    const double sz = z * scale.z;
    const int z0 = std::min(int(sz), last.z), z1 = std::min(z0 + 1, last.z);
    const double fz = sz - z0;
    for (int y = 0; y < dims.y; ++y) {
      const double sy = y * scale.y;
      const int y0 = std::min(int(sy), last.y), y1 = std::min(y0 + 1, last.y);
      const double fy = sy - y0;
      for (int x = 0; x < dims.x; ++x) {
        const double sx = x * scale.x;
        double value = 0.0;
        if (sx <= last.x && sy <= last.y && sz <= last.z) {
          const int x0 = std::min(int(sx), last.x), x1 = std::min(x0 + 1, last.x);
          const double fx = sx - x0;
          const double c00 = at(x0, y0, z0) + (at(x1, y0, z0) - at(x0, y0, z0)) * fx;
          const double c10 = at(x0, y1, z0) + (at(x1, y1, z0) - at(x0, y1, z0)) * fx;
          const double c01 = at(x0, y0, z1) + (at(x1, y0, z1) - at(x0, y0, z1)) * fx;
          const double c11 = at(x0, y1, z1) + (at(x1, y1, z1) - at(x0, y1, z1)) * fx;
          const double c0 = c00 + (c10 - c00) * fy, c1 = c01 + (c11 - c01) * fy;
          value = c0 + (c1 - c0) * fz;
        }
        const int n = noise > 0 ? int(rnd() % uint32_t(2 * noise + 1)) - noise : 0;
        v.samples[v.index(x, y, z)] = uint8_t(std::clamp(int(std::lround(value)) + n, 0, 255));
      }
    }
  }
  return v;
}

}  // namespace microsim::test
