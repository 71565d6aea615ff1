#pragma once
// The cell table: one 32-bit entry per brick-sized cell of the LLO's cube, saying what
// a ray meets there, so one proxy can stand for a whole region of leaves and its
// fragment walks the cells front to back (skipping, closed form or sampling). Entry:
//   bits 0-1  kind: 0 white (not stored, every voxel 0), 1 mean-only, 2 brick
//   bit 2     visible: the transfer function gives some voxel of the leaf opacity
//   mean:  bits 8-15 value, bits 16-23 label
//   brick: bits 3-11, 12-20, 21-29 the atlas slot's x, y, z (in slots)
// A brick leaf without an atlas slot (a paged atlas has not sent it yet, or evicted it)
// is entered as mean-only, with the brick's mean: the coarser level stands in for it.
// Invisible leaves keep their value or slot: a borderless atlas reads a neighbour's
// voxels across a brick face whether or not the neighbour itself is drawn.
// Held in a GL buffer texture (usamplerBuffer, x fastest) with a CPU shadow; updates
// send only the runs of entries that changed. Render thread; GL current. Allocates at
// construction; update() allocates only while its dirty list grows.
#include <cstdint>
#include <span>
#include <vector>

#include "render/brick_atlas.h"
#include "render/gl_util.h"
#include "scene/llo.h"

namespace microsim {

class CellTable {
 public:
  explicit CellTable(const Llo& llo);

  // Re-derives, from the LLO, the atlas's slots and `visible` (per node: 0 when the
  // transfer function makes it transparent), the entries of every cell under the
  // changed leaves and the roots of changed subtrees, then uploads the entries that
  // changed in one pass. Returns the bytes sent.
  size_t update(const Llo& llo, const BrickAtlas& atlas, std::span<const uint8_t> visible,
                std::span<const uint32_t> leaves, std::span<const CodeKey> roots);
  // The same over the whole cube.
  size_t updateAll(const Llo& llo, const BrickAtlas& atlas, std::span<const uint8_t> visible);

  GLuint texture() const noexcept { return texture_.get(); }
  int cellsPerAxis() const noexcept { return cells_; }
  size_t bytes() const noexcept { return shadow_.size() * sizeof(uint32_t); }
  size_t uploadCalls() const noexcept { return calls_; }  // buffer updates so far
  uint32_t entry(int cx, int cy, int cz) const noexcept { return shadow_[index(cx, cy, cz)]; }

  static constexpr uint32_t kKindMask = 3u, kMean = 1u, kBrick = 2u, kVisible = 4u;
  static uint32_t encode(const Llo& llo, const BrickAtlas& atlas, std::span<const uint8_t> visible, uint32_t leaf);

 private:
  size_t index(int cx, int cy, int cz) const noexcept {
    return (size_t(cz) * size_t(cells_) + size_t(cy)) * size_t(cells_) + size_t(cx);
  }
  // Re-derives the entries of the cells that meet the voxel box [lo, hi).
  void mark(const Llo& llo, const BrickAtlas& atlas, std::span<const uint8_t> visible, glm::ivec3 lo, glm::ivec3 hi);
  size_t flush();
  int cells_ = 1;
  size_t calls_ = 0;
  std::vector<uint32_t> shadow_;
  std::vector<uint32_t> dirty_;  // indices changed since the last flush
  gl::Buffer buffer_;
  gl::Texture texture_;
};

}  // namespace microsim
