#pragma once
// Where the blood stands: each pool (a body of blood and rinse poured at a seed) fills
// the cavity from its lowest reachable voxel up, along gravity, and runs off when it
// reaches open air. A priority flood from the seed (lowest voxel first, ties by index:
// deterministic) takes whole voxels in turn; the last layer (the voxels within half a
// voxel of the surface's height) shares what is left evenly, so the surface lies level.
// Poured onto a slope, the blood runs down it (the path it takes holds none) and pools
// at the foot; poured into a basin with a lower one beside it, it fills the first to
// the ridge, then spills into the second. Two pools that meet become one.
// Volume-conserving: what the pools hold is what was poured, less what ran off (counted).
// No threads; settle() allocates only while its scratch grows.
#include <cstdint>
#include <queue>
#include <unordered_map>
#include <vector>

#include <glm/glm.hpp>

#include "scene/fluid/field_grid.h"

namespace microsim {

struct Pool {
  uint32_t seed = 0;    // a cavity voxel it was poured at
  double blood = 0.0;   // [voxel volumes]
  double saline = 0.0;  // rinse [voxel volumes]
  double total() const noexcept { return blood + saline; }
};

struct WetVoxel {
  uint32_t index = 0;  // FieldGrid::index
  float fill = 0.0f;   // of the voxel's volume, 0..1
  uint16_t pool = 0;   // which pool
};

struct SettleResult {
  double runoff_blood = 0.0, runoff_saline = 0.0;  // ran over the edge this settle [voxel volumes]
  size_t wet_rim = 0;                              // rim voxels at least half under blood
  int merged = 0;                                  // pools that joined another
};

class PoolFlow {
 public:
  // `up`: against gravity (unit), in the scan's frame; spacing [mm].
  PoolFlow(glm::ivec3 dims, glm::dvec3 spacing_mm, glm::dvec3 up);
  // Settles every pool; empty pools and pools merged into others are removed (their
  // index is remapped through `remap`, -1: gone). `wet`: every wet voxel, by index.
  void settle(FieldGrid& g, std::vector<Pool>& pools, std::vector<WetVoxel>& wet, std::vector<int>& remap, SettleResult& out);
  double height(size_t i) const noexcept;

 private:
  using Entry = std::pair<double, uint32_t>;  // height, index
  bool floodOne(FieldGrid& g, std::vector<Pool>& pools, size_t p, std::vector<WetVoxel>& wet, SettleResult& out, int& merge_into);
  void clearMarks(FieldGrid& g) noexcept;
  glm::ivec3 dims_;
  std::vector<double> hx_, hy_, hz_;
  double layer_ = 1.0;  // a voxel's height [mm]
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap_;
  std::vector<uint32_t> touched_, popped_;
  std::unordered_map<uint32_t, uint16_t> owner_;
};

}  // namespace microsim
