#pragma once
// The LLO code key (L, x, y, z) of the paper, packed in 64 bits.
// Level 0 is the root; a node at level L in a tree of 2^n voxels per side has edge
// 2^(n-L) voxels and level coordinates x, y, z in [0, 2^L). Every operation is O(1),
// constexpr, noexcept and allocation-free: safe on the haptic thread.
#include <cstdint>

namespace microsim {

class CodeKey {
 public:
  static constexpr int kCoordBits = 19;  // up to 2^19 voxels per side
  static constexpr int kMaxLevel = kCoordBits;
  static constexpr uint64_t kCoordMask = (uint64_t{1} << kCoordBits) - 1;

  constexpr CodeKey() noexcept = default;
  constexpr CodeKey(int level, uint32_t x, uint32_t y, uint32_t z) noexcept
      : bits_((uint64_t(level) << (3 * kCoordBits)) | (uint64_t(z & kCoordMask) << (2 * kCoordBits)) |
              (uint64_t(y & kCoordMask) << kCoordBits) | uint64_t(x & kCoordMask)) {}
  static constexpr CodeKey fromBits(uint64_t bits) noexcept {
    CodeKey k;
    k.bits_ = bits;
    return k;
  }
  static constexpr CodeKey root() noexcept { return CodeKey(0, 0, 0, 0); }

  constexpr uint64_t bits() const noexcept { return bits_; }
  constexpr int level() const noexcept { return int(bits_ >> (3 * kCoordBits)); }
  constexpr uint32_t x() const noexcept { return uint32_t(bits_ & kCoordMask); }
  constexpr uint32_t y() const noexcept { return uint32_t((bits_ >> kCoordBits) & kCoordMask); }
  constexpr uint32_t z() const noexcept { return uint32_t((bits_ >> (2 * kCoordBits)) & kCoordMask); }

  // True when the key is well formed: level within range, coordinates < 2^level.
  constexpr bool valid() const noexcept {
    const int l = level();
    if (l > kMaxLevel || (bits_ >> (3 * kCoordBits + 5)) != 0) return false;
    const uint32_t lim = uint32_t{1} << l;
    return x() < lim && y() < lim && z() < lim;
  }

  // Precondition: level() > 0.
  constexpr CodeKey parent() const noexcept { return CodeKey(level() - 1, x() >> 1, y() >> 1, z() >> 1); }
  // Child i: bit 0 selects the high x half, bit 1 y, bit 2 z. Precondition: level() < kMaxLevel.
  constexpr CodeKey child(int i) const noexcept {
    return CodeKey(level() + 1, (x() << 1) | uint32_t(i & 1), (y() << 1) | uint32_t((i >> 1) & 1),
                   (z() << 1) | uint32_t((i >> 2) & 1));
  }
  // Which child of its parent this node is (same bit layout as child()).
  constexpr int childIndex() const noexcept { return int((x() & 1) | ((y() & 1) << 1) | ((z() & 1) << 2)); }
  // Face/edge/corner neighbour at the same level; false when it lies outside the tree.
  constexpr bool neighbour(int dx, int dy, int dz, CodeKey& out) const noexcept {
    const int64_t lim = int64_t{1} << level();
    const int64_t nx = int64_t(x()) + dx, ny = int64_t(y()) + dy, nz = int64_t(z()) + dz;
    if (nx < 0 || ny < 0 || nz < 0 || nx >= lim || ny >= lim || nz >= lim) return false;
    out = CodeKey(level(), uint32_t(nx), uint32_t(ny), uint32_t(nz));
    return true;
  }
  // Edge length in voxels in a tree of 2^tree_log2 voxels per side.
  constexpr uint32_t edge(int tree_log2) const noexcept { return uint32_t{1} << (tree_log2 - level()); }
  // Voxel coordinate of the node's low corner on each axis.
  constexpr uint32_t originX(int tree_log2) const noexcept { return x() << (tree_log2 - level()); }
  constexpr uint32_t originY(int tree_log2) const noexcept { return y() << (tree_log2 - level()); }
  constexpr uint32_t originZ(int tree_log2) const noexcept { return z() << (tree_log2 - level()); }
  // The key of the level-L node containing voxel (vx, vy, vz).
  static constexpr CodeKey containing(int level, int tree_log2, uint32_t vx, uint32_t vy, uint32_t vz) noexcept {
    const int s = tree_log2 - level;
    return CodeKey(level, vx >> s, vy >> s, vz >> s);
  }

  friend constexpr bool operator==(CodeKey a, CodeKey b) noexcept { return a.bits_ == b.bits_; }

 private:
  uint64_t bits_ = 0;
};

}  // namespace microsim
