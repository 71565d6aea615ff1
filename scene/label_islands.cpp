#include "scene/label_islands.h"

#include <array>

namespace microsim {
namespace {

// Walks every face-connected component once, in scan order of its first voxel; for
// each, `visit(label, members, size)` with the members' indices when size < keep (else
// an empty list: a big component is only counted).
template <typename Visit>
void eachComponent(const std::vector<uint8_t>& labels, glm::ivec3 d, size_t keep, Visit&& visit) {
  const size_t n = labels.size(), sx = 1, sy = size_t(d.x), sz = size_t(d.x) * size_t(d.y);
  std::vector<uint8_t> seen(n, 0);
  std::vector<uint32_t> stack, members;
  for (size_t start = 0; start < n; ++start) {
    if (seen[start]) continue;
    const uint8_t l = labels[start];
    size_t size = 0;
    members.clear();
    stack.clear();
    stack.push_back(uint32_t(start));
    seen[start] = 1;
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      ++size;
      if (size < keep) members.push_back(uint32_t(i));
      const int x = int(i % sy), y = int((i / sy) % size_t(d.y)), z = int(i / sz);
      const auto push = [&](bool inside, size_t j) {
        if (inside && !seen[j] && labels[j] == l) {
          seen[j] = 1;
          stack.push_back(uint32_t(j));
        }
      };
      push(x > 0, i - sx);
      push(x + 1 < d.x, i + sx);
      push(y > 0, i - sy);
      push(y + 1 < d.y, i + sy);
      push(z > 0, i - sz);
      push(z + 1 < d.z, i + sz);
    }
    if (size >= keep) members.clear();
    visit(l, members, size);
  }
}

}  // namespace

IslandStats mergeLabelIslands(std::vector<uint8_t>& labels, glm::ivec3 d, size_t min_voxels) {
  IslandStats st;
  if (min_voxels <= 1 || labels.empty()) return st;
  const size_t sy = size_t(d.x), sz = size_t(d.x) * size_t(d.y);
  for (int pass = 0; pass < 4; ++pass) {
    size_t merged = 0;
    std::vector<std::pair<std::vector<uint32_t>, uint8_t>> changes;  // applied after the walk: one pass sees one labelling
    eachComponent(labels, d, min_voxels, [&](uint8_t l, const std::vector<uint32_t>& members, size_t size) {
      if (size >= min_voxels) return;
      std::array<uint32_t, 256> votes{};
      for (const uint32_t m : members) {
        const size_t i = m;
        const int x = int(i % sy), y = int((i / sy) % size_t(d.y)), z = int(i / sz);
        const auto vote = [&](bool inside, size_t j) {
          if (inside && labels[j] != l) ++votes[labels[j]];
        };
        vote(x > 0, i - 1);
        vote(x + 1 < d.x, i + 1);
        vote(y > 0, i - sy);
        vote(y + 1 < d.y, i + sy);
        vote(z > 0, i - sz);
        vote(z + 1 < d.z, i + sz);
      }
      int best = -1;
      for (int k = 0; k < 256; ++k)
        if (votes[size_t(k)] > 0 && (best < 0 || votes[size_t(k)] > votes[size_t(best)])) best = k;
      if (best < 0) return;  // alone in the volume
      changes.emplace_back(members, uint8_t(best));
      ++merged;
    });
    for (const auto& [members, to] : changes)
      for (const uint32_t m : members) labels[m] = to;
    for (const auto& c : changes) st.voxels += c.first.size();
    st.components += merged;
    if (merged == 0) break;
  }
  return st;
}

std::vector<size_t> countLabelIslands(const std::vector<uint8_t>& labels, glm::ivec3 d, size_t min_voxels) {
  std::vector<size_t> counts(256, 0);
  eachComponent(labels, d, min_voxels, [&](uint8_t l, const std::vector<uint32_t>&, size_t size) {
    if (size < min_voxels) ++counts[l];
  });
  return counts;
}

}  // namespace microsim
