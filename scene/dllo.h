#pragma once
// The Dynamic LLO of Wang et al.: successive LLOs differenced into dLLOs that hold only
// what changed, and applied in turn to a working LLO.
//
// Differencing(A, B) walks two LLOs of the same geometry together and clips B into
// dLLO B; A is not changed. Its termination table (the paper's Table 1, completed in
// docs/DLLO.md), for octant A and octant B, E/L/I = empty/leaf/intermediate:
//   E E -> 1                 nothing there before or after
//   E L -> 0  replace        a new leaf
//   E I -> 0  replace        a new subtree
//   L E -> 0  clear          the leaf vanished: a clear marker is kept
//   L L -> 1 if the leaves are equal (same label, samples within τ), else 0 replace
//   L I -> 0  replace        the leaf was subdivided
//   I E -> 0  clear          the subtree vanished
//   I L -> 0  replace        the subtree merged into one leaf
//   I I -> recurse into the eight child pairs; 1 when all eight return 1 (the
//          intermediate node then has no descendants and goes too), else 0 descend
// The return value 1 means "B's octant is empty or removed from dLLO B".
#include <cstdint>
#include <vector>

#include "scene/border_mask.h"
#include "scene/llo.h"

namespace microsim {

enum class DlloOp : uint8_t {
  kDescend = 0,  // an intermediate node present in A and B; absent children are unchanged
  kReplace = 1,  // this node and everything below it (as given) replace A's octant
  kClear = 2,    // A's octant becomes empty (white)
};

struct DlloNode {
  CodeKey key;
  DlloOp op = DlloOp::kDescend;
  NodeKind kind = NodeKind::kInterior;  // for kReplace nodes: what the new node is
  uint8_t child_mask = 0;               // kDescend / kReplace interior: children that follow
  uint8_t min = 0, max = 0, mean = 0, label = 0;
  uint32_t label_mask = 0;
  uint32_t brick = 0;                   // kReplace brick: index into the dLLO's bricks
};

struct Dllo {
  std::vector<DlloNode> nodes;          // preorder; empty means "no change"
  std::vector<uint8_t> samples, labels; // bricks of brickVoxels() each (labels may be empty)
  size_t brick_count = 0;
  size_t changed_octants = 0;           // top-level replace and clear nodes
  size_t bytes() const noexcept;        // as stored in a .dllo file
};

// dLLO of B against A (same geometry; throws std::invalid_argument otherwise).
// tolerance: leaves whose samples all differ by at most τ (and whose labels are
// equal) count as unchanged.
Dllo differenceLlo(const Llo& a, const Llo& b, int tolerance = 0);

struct ApplyChanges {
  std::vector<uint32_t> leaves;   // new or rewritten brick/mean leaves (to upload)
  std::vector<CodeKey> roots;     // roots of replaced or cleared subtrees (display order)
  // Per entry of `leaves`: the neighbours whose borders mirror a changed voxel (see
  // scene/border_mask.h). A leaf that replaced a leaf of the same octant is compared
  // voxel by voxel; any other gets every border.
  std::vector<BorderChange> borders;
  // Roots whose whole surroundings need fresh borders: cleared subtrees, and replaced
  // ones that were not a leaf for a leaf (their new leaves are in `leaves` too).
  std::vector<CodeKey> border_roots;
  size_t bricks_written = 0;
};

enum class ApplyStatus : uint8_t { kOk, kMismatch, kNodePoolFull, kBrickPoolFull };

// Applies d to `working` in place, taking nodes and bricks from its spare pools
// (no Llo allocation). `changes` may be null; its vectors may grow. A dLLO that does
// not fit the tree (a descend into a leaf, say) gives kMismatch; the tree is then
// partly updated and should be rebuilt.
// `undo`, when given, is overwritten with the reverse dLLO: the subtrees d replaced or
// cleared, as they were (a clear where an octant was empty), so applying it to the
// result gives the tree back exactly. It allocates as it grows, and is meaningless
// unless kOk is returned.
[[nodiscard]] ApplyStatus applyDllo(Llo& working, const Dllo& d, ApplyChanges* changes = nullptr,
                                    Dllo* undo = nullptr);

}  // namespace microsim
