#include "render/cell_table.h"

#include <algorithm>

namespace microsim {
namespace {
// Entries closer than this many apart go in one upload: a few bytes resent is cheaper
// than another driver call.
constexpr uint32_t kMergeGap = 16;
}  // namespace

CellTable::CellTable(const Llo& llo) : cells_(llo.cellsPerAxis()) {
  shadow_.assign(size_t(cells_) * size_t(cells_) * size_t(cells_), 0);
  buffer_ = gl::createBuffer();
  glNamedBufferStorage(buffer_.get(), GLsizeiptr(bytes()), shadow_.data(), GL_DYNAMIC_STORAGE_BIT);
  texture_ = gl::createTexture(GL_TEXTURE_BUFFER);
  glTextureBuffer(texture_.get(), GL_R32UI, buffer_.get());
  dirty_.reserve(4096);
  gl::check("CellTable");
}

uint32_t CellTable::encode(const Llo& llo, const BrickAtlas& atlas, std::span<const uint8_t> visible, uint32_t leaf) {
  if (leaf == kNoNode) return 0;
  const LloNode& n = llo.node(leaf);
  const uint32_t shown = visible[leaf] ? kVisible : 0u;
  // A brick without a slot (a paged atlas has not sent it, or evicted it) stands in as
  // its mean, the octree's coarser level, until it is sent.
  if (n.kind == NodeKind::kMean || (n.kind == NodeKind::kBrick && atlas.slotOf(n.brick) == BrickAtlas::kNoSlot))
    return kMean | shown | (uint32_t(n.mean) << 8) | (uint32_t(n.label) << 16);
  if (n.kind != NodeKind::kBrick) return 0;
  const glm::ivec3 s = atlas.brickCell(n.brick);
  return kBrick | shown | (uint32_t(s.x) << 3) | (uint32_t(s.y) << 12) | (uint32_t(s.z) << 21);
}

void CellTable::mark(const Llo& llo, const BrickAtlas& atlas, std::span<const uint8_t> visible, glm::ivec3 lo,
                     glm::ivec3 hi) {
  const int s = llo.meta().brick_log2;
  const glm::ivec3 clo = glm::max(lo >> s, glm::ivec3(0));
  const glm::ivec3 chi = glm::min(((hi - 1) >> s) + 1, glm::ivec3(cells_));
  for (int z = clo.z; z < chi.z; ++z)
    for (int y = clo.y; y < chi.y; ++y)
      for (int x = clo.x; x < chi.x; ++x) {
        const uint32_t e = encode(llo, atlas, visible, llo.leafAtCell(x, y, z));
        const size_t i = index(x, y, z);
        if (shadow_[i] == e) continue;
        shadow_[i] = e;
        dirty_.push_back(uint32_t(i));
      }
}

size_t CellTable::update(const Llo& llo, const BrickAtlas& atlas, std::span<const uint8_t> visible,
                         std::span<const uint32_t> leaves, std::span<const CodeKey> roots) {
  for (uint32_t i : leaves) {
    const LloNode& n = llo.node(i);
    if (n.kind != NodeKind::kBrick && n.kind != NodeKind::kMean) continue;
    const glm::ivec3 o = llo.nodeOrigin(n);
    mark(llo, atlas, visible, o, o + llo.nodeEdge(n));
  }
  for (CodeKey k : roots) {
    const glm::ivec3 o = llo.keyOrigin(k);
    mark(llo, atlas, visible, o, o + llo.keyEdge(k));
  }
  return flush();
}

size_t CellTable::updateAll(const Llo& llo, const BrickAtlas& atlas, std::span<const uint8_t> visible) {
  mark(llo, atlas, visible, glm::ivec3(0), glm::ivec3(llo.treeEdge()));
  return flush();
}

size_t CellTable::flush() {
  if (dirty_.empty()) return 0;
  std::sort(dirty_.begin(), dirty_.end());
  size_t bytes = 0;
  size_t a = 0;
  while (a < dirty_.size()) {
    size_t b = a + 1;
    while (b < dirty_.size() && dirty_[b] - dirty_[b - 1] <= kMergeGap) ++b;
    const uint32_t first = dirty_[a], count = dirty_[b - 1] - first + 1;
    ++calls_;
    glNamedBufferSubData(buffer_.get(), GLintptr(first) * 4, GLsizeiptr(count) * 4, shadow_.data() + first);
    bytes += size_t(count) * 4;
    a = b;
  }
  dirty_.clear();
  return bytes;
}

}  // namespace microsim
