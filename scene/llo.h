#pragma once
// The Linear Level Octree (LLO) of Wang et al.: a cube of 2^n voxels per side,
// subdivided until an octant is white (all transparent: not stored), homogeneous
// (a mean-only leaf) or of the minimum edge 2^l (a voxel brick of (2^l)^3 samples
// and labels).
//
// Storage is linear: nodes live in one array (index 0 is the root), bricks in one
// pool, and a table maps every brick-sized cell of the cube to the leaf that covers
// it, so a voxel lookup is O(1). Node and brick pools are allocated at construction
// or reserve() with spare capacity; edits (cutting, dLLO application) take from that
// spare and never allocate.
//
// Threading: an Llo has no internal synchronisation. One thread owns each copy; the
// simulator keeps one copy on the haptic thread and one on the render thread and
// replays the same edit records on both.
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "scene/code_key.h"
#include "scene/volume.h"

namespace microsim {

inline constexpr uint32_t kNoNode = 0xffffffffu;
inline constexpr uint32_t kNoBrick = 0xffffffffu;

enum class NodeKind : uint8_t {
  kEmpty = 0,     // white: nothing stored (only the root may be empty)
  kInterior = 1,  // eight child slots, kNoNode where the child is white
  kMean = 2,      // homogeneous leaf: every voxel reconstructs to `mean`, label `label`
  kBrick = 3,     // leaf of the minimum edge with its voxels in the brick pool
};

struct LloNode {
  CodeKey key;
  uint32_t children[8];  // kInterior only
  uint32_t brick;        // kBrick only: brick pool slot
  uint32_t label_mask;   // bit l: label l occurs (l < 31); bit 31: a label >= 31 occurs
  NodeKind kind;
  uint8_t min, max;      // sample range in the octant (a bound for interior nodes)
  uint8_t mean;          // rounded mean sample
  uint8_t label;         // kMean: the octant's single label
};

// A node's statistics (sample range, mean, label and labels present) copied from another
// node, an LLO's or a dLLO's.
template <typename To, typename From>
void copyNodeStats(To& to, const From& from) noexcept {
  to.min = from.min;
  to.max = from.max;
  to.mean = from.mean;
  to.label = from.label;
  to.label_mask = from.label_mask;
}

struct LloParams {
  int min_edge = 8;        // 2^l voxels; leaves are never smaller
  double variance = 0.0;   // ν: an octant becomes a mean leaf when the mean squared error
                           // of reconstructing it from its rounded mean is below ν
                           // (ν = 0: only exactly constant octants)
  int threshold = 0;       // samples <= threshold with label 0 are transparent (white);
                           // -1 keeps every voxel
};

inline uint32_t labelBit(uint8_t label) noexcept { return label < 31 ? (1u << label) : (1u << 31); }

// Outcome of an edit on the real-time path.
enum class EditStatus : uint8_t { kOk, kWhite, kNodePoolFull, kBrickPoolFull };

class Llo {
 public:
  // Geometry and provenance shared by every copy.
  struct Meta {
    glm::ivec3 dims{0};              // real extent [voxels]; the cube beyond is padding
    glm::dvec3 spacing_mm{1.0};      // [mm]
    glm::dmat4 voxel_to_world{1.0};  // [mm]
    IntensityWindow window;
    LloParams params;
    int tree_log2 = 0;               // n: the cube is 2^n voxels per side
    int brick_log2 = 3;              // l: bricks are 2^l voxels per side
    bool has_labels = false;         // false: every label is 0 and files omit them
  };

  Llo() = default;
  // An empty tree (root kEmpty) with pools for `node_capacity` nodes and
  // `brick_capacity` bricks. Allocates; throws std::length_error for absurd sizes.
  Llo(const Meta& meta, size_t node_capacity, size_t brick_capacity);
  // The bytes such a tree allocates (its pools, free lists and cell index), saturating:
  // what a reader checks against the memory budget first. Does not allocate.
  static uint64_t bytesFor(const Meta& meta, uint64_t node_capacity, uint64_t brick_capacity) noexcept;

  // Whether `o` has this copy's meta and pool sizes (copies of one encode, as the
  // session's haptic LLO and its reset snapshot are). Setup time.
  bool sameShape(const Llo& o) const noexcept;
  // Puts this copy back to the state of `o`, which must be sameShape(): a session reset
  // on the haptic thread. noexcept and allocation-free (every pool is as large already
  // and the free lists keep their reserved capacity); O(stored bytes), a memcpy.
  void restoreFrom(const Llo& o) noexcept;

  // Grows the pools by the given spare capacity (setup time; allocates).
  void reserveSpare(size_t extra_nodes, size_t extra_bricks);

  const Meta& meta() const noexcept { return meta_; }
  int treeEdge() const noexcept { return 1 << meta_.tree_log2; }
  int brickEdge() const noexcept { return 1 << meta_.brick_log2; }
  size_t brickVoxels() const noexcept { return size_t(1) << (3 * meta_.brick_log2); }
  int cellsPerAxis() const noexcept { return 1 << (meta_.tree_log2 - meta_.brick_log2); }

  // Nodes: indices < nodeSlots(); freed slots have kind kEmpty and are not reachable.
  size_t nodeSlots() const noexcept { return node_used_; }
  size_t nodeCount() const noexcept { return node_used_ - free_nodes_.size(); }
  size_t brickCount() const noexcept { return brick_used_ - free_bricks_.size(); }
  size_t nodeCapacity() const noexcept { return nodes_.size(); }
  size_t brickCapacity() const noexcept { return brick_capacity_; }
  size_t spareNodes() const noexcept { return nodes_.size() - nodeCount(); }
  size_t spareBricks() const noexcept { return brick_capacity_ - brickCount(); }
  const LloNode& node(uint32_t i) const noexcept { return nodes_[i]; }
  LloNode& node(uint32_t i) noexcept { return nodes_[i]; }
  const LloNode& root() const noexcept { return nodes_[0]; }

  // Bricks: brickEdge()^3 samples and labels, x fastest.
  const uint8_t* brickSamples(uint32_t b) const noexcept { return samples_.data() + size_t(b) * brickVoxels(); }
  uint8_t* brickSamples(uint32_t b) noexcept { return samples_.data() + size_t(b) * brickVoxels(); }
  const uint8_t* brickLabels(uint32_t b) const noexcept { return labels_.data() + size_t(b) * brickVoxels(); }
  uint8_t* brickLabels(uint32_t b) noexcept { return labels_.data() + size_t(b) * brickVoxels(); }

  // Leaf covering brick cell (cx, cy, cz), or kNoNode where white. O(1), noexcept.
  uint32_t leafAtCell(int cx, int cy, int cz) const noexcept {
    return cell_leaf_[(size_t(cz) * size_t(cellsPerAxis()) + size_t(cy)) * size_t(cellsPerAxis()) + size_t(cx)];
  }
  // Voxel queries in cube coordinates [0, treeEdge()); out-of-cube reads give 0.
  // O(1), noexcept, no allocation: safe on the haptic thread.
  uint8_t sampleAt(int x, int y, int z) const noexcept;
  uint8_t labelAt(int x, int y, int z) const noexcept;
  // Copies the row of `len` voxels from (x0, y, z) along +x, coordinates clamped to
  // the cube as trilinear sampling clamps them; one leaf lookup per brick cell.
  // `labels` may be null to copy the samples alone.
  void copyRowClamped(int x0, int y, int z, int len, uint8_t* samples, uint8_t* labels) const noexcept;
  // Copies the box of `size` voxels from `lo` (x fastest), clamped the same way; one
  // leaf lookup per brick cell the box meets. Boxes up to kMaxCopyEdge on each axis
  // (a brick slot with its border fits); larger ones fall back to rows. `labels` may
  // be null.
  static constexpr int kMaxCopyEdge = 64;
  void copyBoxClamped(glm::ivec3 lo, glm::ivec3 size, uint8_t* samples, uint8_t* labels) const noexcept;
  // The box of brick cell `cell` padded by one voxel on every side (a brick atlas
  // slot), clamped the same way, into rows `row_stride` bytes apart and slices
  // `slice_stride` apart (0: packed), so that several slots can be laid side by side.
  // `labels` may be null.
  void copyPaddedCell(glm::ivec3 cell, uint8_t* samples, uint8_t* labels, size_t row_stride = 0,
                      size_t slice_stride = 0) const noexcept;
  // Trilinear sample at p [voxels] (voxel centres at i + 0.5, clamped to the cube).
  float sampleTrilinear(glm::vec3 p) const noexcept;

  // Reconstructs the real extent as a dense volume (setup time; allocates).
  Volume decode() const;
  // Reconstructs the whole cube, samples and labels (for reference rendering).
  void decodeCube(std::vector<uint8_t>& samples, std::vector<uint8_t>& labels) const;

  // ---- edits (noexcept, allocation-free; take from the spare pools) ----
  // Makes the voxel at (x, y, z) live in a brick: splits a mean leaf down to brick size
  // (children keep its value) and turns the brick-sized mean leaf into a voxel brick.
  // On success *leaf is the brick leaf. `on_split` (may be null) is called with every
  // node that turned from leaf into interior, before its children are used.
  using SplitCallback = void (*)(void* ctx, uint32_t node);
  [[nodiscard]] EditStatus ensureBrickAt(int x, int y, int z, uint32_t* leaf, SplitCallback on_split = nullptr,
                                          void* ctx = nullptr) noexcept;
  // Recomputes a brick leaf's min, max, mean and label mask after its voxels changed,
  // and widens its ancestors' ranges.
  void refreshBrickStats(uint32_t leaf) noexcept;

  // ---- building (setup, or the dLLO applier; no allocation while capacity lasts) ----
  [[nodiscard]] uint32_t allocNode() noexcept;     // kNoNode when full
  [[nodiscard]] uint32_t allocBrick() noexcept;    // kNoBrick when full
  void freeNode(uint32_t i) noexcept;
  void freeBrick(uint32_t b) noexcept;
  // Rewrites the cell table under node i (after it became a leaf, or white when
  // `clear`), in O(cells covered).
  void mapCells(uint32_t i, bool clear = false) noexcept;
  // Edge [voxels] and origin [voxels] of a node.
  int nodeEdge(const LloNode& n) const noexcept { return int(n.key.edge(meta_.tree_log2)); }
  glm::ivec3 nodeOrigin(const LloNode& n) const noexcept { return keyOrigin(n.key); }
  // The same for a key, whether or not its node exists.
  int keyEdge(CodeKey k) const noexcept { return int(k.edge(meta_.tree_log2)); }
  glm::ivec3 keyOrigin(CodeKey k) const noexcept {
    return {int(k.originX(meta_.tree_log2)), int(k.originY(meta_.tree_log2)), int(k.originZ(meta_.tree_log2))};
  }
  // Finds the node with key k by descending from the root; kNoNode if absent.
  uint32_t find(CodeKey k) const noexcept;

  // Bytes held by stored nodes and bricks (the LLO's size, as the paper counts it).
  size_t storedBytes() const noexcept;

 private:
  template <bool kLabel>
  uint8_t voxelAt(int x, int y, int z) const noexcept;  // labelAt or sampleAt
  Meta meta_;
  std::vector<LloNode> nodes_;
  size_t node_used_ = 0;
  std::vector<uint32_t> free_nodes_;  // capacity reserved: push never allocates
  std::vector<uint8_t> samples_, labels_;
  size_t brick_capacity_ = 0, brick_used_ = 0;
  std::vector<uint32_t> free_bricks_;
  std::vector<uint32_t> cell_leaf_;
};

}  // namespace microsim
