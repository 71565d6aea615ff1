#include "scene/fluid/pool_flow.h"

#include <algorithm>
#include <cmath>

namespace microsim {

PoolFlow::PoolFlow(glm::ivec3 dims, glm::dvec3 sp, glm::dvec3 up) : dims_(dims) {
  up = glm::normalize(up);
  hx_.resize(size_t(dims.x));
  hy_.resize(size_t(dims.y));
  hz_.resize(size_t(dims.z));
  for (int x = 0; x < dims.x; ++x) hx_[size_t(x)] = (x + 0.5) * sp.x * up.x;
  for (int y = 0; y < dims.y; ++y) hy_[size_t(y)] = (y + 0.5) * sp.y * up.y;
  for (int z = 0; z < dims.z; ++z) hz_[size_t(z)] = (z + 0.5) * sp.z * up.z;
  layer_ = std::max({std::abs(up.x) * sp.x, std::abs(up.y) * sp.y, std::abs(up.z) * sp.z});
}

double PoolFlow::height(size_t i) const noexcept {
  const size_t x = i % size_t(dims_.x), y = i / size_t(dims_.x) % size_t(dims_.y), z = i / (size_t(dims_.x) * size_t(dims_.y));
  return hx_[x] + hy_[y] + hz_[z];
}

void PoolFlow::clearMarks(FieldGrid& g) noexcept {
  for (uint32_t i : touched_) g[i] &= uint8_t(~(FieldGrid::kQueued | FieldGrid::kClaimed));
  touched_.clear();
  owner_.clear();
}

void PoolFlow::settle(FieldGrid& g, std::vector<Pool>& pools, std::vector<WetVoxel>& wet, std::vector<int>& remap,
                      SettleResult& out) {
  remap.resize(pools.size());
  for (size_t p = 0; p < pools.size(); ++p) remap[p] = int(p);
  std::vector<uint8_t> alive(pools.size(), 1);
  for (;;) {
    clearMarks(g);
    wet.clear();
    int merge_into = -1;
    size_t merged_pool = 0;
    for (size_t p = 0; p < pools.size() && merge_into < 0; ++p) {
      if (!alive[p]) continue;
      if (!(pools[p].total() > 1e-9) || !(g[pools[p].seed] & FieldGrid::kCavity)) {
        alive[p] = 0;  // empty, or poured where no cavity is (it ran off)
        out.runoff_blood += pools[p].blood;
        out.runoff_saline += pools[p].saline;
        continue;
      }
      if (!floodOne(g, pools, p, wet, out, merge_into)) merged_pool = p;
    }
    if (merge_into < 0) break;
    // One body now: pour this pool into the one it met, and settle them all again.
    Pool& into = pools[size_t(merge_into)];
    into.blood += pools[merged_pool].blood;
    into.saline += pools[merged_pool].saline;
    pools[merged_pool] = Pool{};
    alive[merged_pool] = 0;
    for (int& r : remap)
      if (r == int(merged_pool)) r = merge_into;
    out.merged++;
  }
  clearMarks(g);
  // Compact: the live pools keep their order.
  std::vector<int> index(pools.size(), -1);
  size_t n = 0;
  for (size_t p = 0; p < pools.size(); ++p)
    if (alive[p]) {
      index[p] = int(n);
      pools[n++] = pools[p];
    }
  pools.resize(n);
  for (int& r : remap) r = r >= 0 ? index[size_t(r)] : -1;
  for (WetVoxel& w : wet) w.pool = uint16_t(index[w.pool]);
  std::sort(wet.begin(), wet.end(), [](const WetVoxel& a, const WetVoxel& b) { return a.index < b.index; });
  out.wet_rim = 0;
  for (const WetVoxel& w : wet)
    if (w.fill >= 0.5f && (g[w.index] & FieldGrid::kRim) && pools[w.pool].blood > 0.5 * pools[w.pool].total()) out.wet_rim++;
}

// Floods pool p; false when it met an earlier pool (merge_into set: nothing added to wet).
bool PoolFlow::floodOne(FieldGrid& g, std::vector<Pool>& pools, size_t p, std::vector<WetVoxel>& wet, SettleResult& out,
                        int& merge_into) {
  Pool& pool = pools[p];
  const double volume = pool.total();
  constexpr uint32_t kEdge = UINT32_MAX;  // the scan's border: open air at the height it is reached
  while (!heap_.empty()) heap_.pop();
  popped_.clear();
  const size_t first_touched = touched_.size();
  const auto unmark = [&] {
    for (size_t k = first_touched; k < touched_.size(); ++k) g[touched_[k]] &= uint8_t(~(FieldGrid::kQueued | FieldGrid::kClaimed));
    touched_.resize(first_touched);
  };
  if (g[pool.seed] & FieldGrid::kClaimed) {
    merge_into = owner_.at(pool.seed);
    return false;
  }
  const auto push = [&](uint32_t i) {
    g[i] |= FieldGrid::kQueued;
    touched_.push_back(i);
    heap_.push({height(i), i});
  };
  push(pool.seed);
  const ptrdiff_t step[3] = {1, ptrdiff_t(dims_.x), ptrdiff_t(dims_.x) * dims_.y};
  // A voxel the blood ran down from (the next one it reached lay lower) holds none yet:
  // it is the path of a fall, or a ridge it ran over. It goes back in the queue, to be
  // filled when the level rises to it.
  size_t standing = 0;
  double last_h = 0.0;
  while (!heap_.empty()) {
    const Entry e = heap_.top();
    const bool air = e.second == kEdge || (g[e.second] & FieldGrid::kOutside);
    // Full: only the rest of the surface's layer still joins it.
    if (double(standing) >= volume && (air || std::abs(e.first - last_h) > 0.5 * layer_)) break;
    heap_.pop();
    if (air) break;  // over the edge: the pool stands no higher
    if (!popped_.empty() && e.first < last_h - 0.5 * layer_) {
      const uint32_t above = popped_.back();
      popped_.pop_back();
      standing--;
      heap_.push({height(above), above});
    }
    popped_.push_back(e.second);
    standing++;
    last_h = e.first;
    const glm::ivec3 v = g.voxelOf(e.second);
    for (int a = 0; a < 3; ++a)
      for (int s = -1; s <= 1; s += 2) {
        glm::ivec3 n = v;
        n[a] += s;
        if (!g.inside(n)) {
          heap_.push({e.first, kEdge});
          continue;
        }
        const uint32_t ni = uint32_t(ptrdiff_t(e.second) + s * step[a]);
        const uint8_t c = g[ni];
        if (c & FieldGrid::kClaimed) {
          merge_into = owner_.at(ni);
          unmark();
          return false;
        }
        if ((c & FieldGrid::kQueued) || !(c & (FieldGrid::kCavity | FieldGrid::kOutside))) continue;
        push(ni);
      }
  }
  // What it holds: whole voxels, and the last layer sharing the rest evenly.
  const double held = std::min(volume, double(standing));
  if (held < volume) {
    const double keep = held / volume;
    out.runoff_blood += pool.blood * (1.0 - keep);
    out.runoff_saline += pool.saline * (1.0 - keep);
    pool.blood *= keep;
    pool.saline *= keep;
  }
  size_t layer = 0, k = popped_.size();
  while (k > 0 && std::abs(height(popped_[k - 1]) - last_h) <= 0.5 * layer_) {
    ++layer;
    --k;
  }
  const size_t whole = standing - layer;
  const float share = layer > 0 ? float(std::clamp((held - double(whole)) / double(layer), 0.0, 1.0)) : 0.0f;
  // Its queue is done with: a later pool may pass where this one only looked.
  for (size_t j = first_touched; j < touched_.size(); ++j) g[touched_[j]] &= uint8_t(~FieldGrid::kQueued);
  for (size_t j = 0; j < popped_.size(); ++j) {
    const uint32_t i = popped_[j];
    g[i] |= FieldGrid::kClaimed;
    owner_[i] = uint16_t(p);
    wet.push_back({i, j < k ? 1.0f : share, uint16_t(p)});
  }
  return true;
}

}  // namespace microsim
