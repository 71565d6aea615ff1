#pragma once
// The node-display-order table of the paper: back-to-front leaf orders for the LLO.
//
// Parallel projection: there are eight view classes (the signs of the view direction);
// the leaves are pre-traversed into one array per class, so a frame does not walk the
// tree. When the tree changes (a cut splits a leaf, a dLLO replaces subtrees), the
// changed subtrees are spliced into each array in place: in a back-to-front order the
// leaves of any subtree are contiguous, for every class.
//
// Perspective projection: the order at each interior node follows the eye's side of
// its three split planes (the paper's FOV regions); this stays correct with the eye
// inside the volume. Children are visited as k ^ far_mask for k = 0..7, where bit a of
// far_mask is set when the high child on axis a is the farther one.
//
// Render thread only. No GL.
#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "scene/llo.h"

namespace microsim {

class DisplayOrder {
 public:
  struct Entry {
    uint32_t node;  // leaf node index
    uint32_t cell;  // index of the leaf's first brick cell, stable across node reuse
  };

  DisplayOrder() = default;
  explicit DisplayOrder(const Llo& llo) { rebuild(llo); }

  // Full pre-traversal of every class (setup, or when the whole tree was replaced).
  void rebuild(const Llo& llo);
  // Splices the subtrees rooted at `roots` (keys valid in the new tree; a root whose
  // subtree did not exist before is widened to its nearest ancestor that had leaves).
  // Cost: one pass over each class array plus the new subtrees. Returns false when
  // it fell back to rebuild().
  bool replaceSubtrees(const Llo& llo, std::span<const CodeKey> roots);

  // far_mask for a view direction (eye towards the scene), any units.
  static int viewClass(glm::dvec3 view_dir) noexcept {
    return (view_dir.x > 0 ? 1 : 0) | (view_dir.y > 0 ? 2 : 0) | (view_dir.z > 0 ? 4 : 0);
  }
  const std::vector<Entry>& parallel(int view_class) const noexcept { return arrays_[size_t(view_class)]; }
  size_t leafCount() const noexcept { return arrays_[0].size(); }

  // Leaves back to front for an eye at eye_vox (voxel units, may be inside the
  // volume). Appends to `out`; allocates only if out's capacity is exceeded.
  static void perspective(const Llo& llo, glm::dvec3 eye_vox, std::vector<uint32_t>& out);

 private:
  static void emit(const Llo& llo, uint32_t node, int view_class, std::vector<Entry>& out);
  std::array<std::vector<Entry>, 8> arrays_;
  std::vector<uint32_t> stamp_;  // per brick cell: which root covers it (scratch)
  // Per brick cell: the node of the arrays' entry that starts there (kNoNode: none).
  // A one-cell root whose new leaf reuses that node index changes no entry.
  std::vector<uint32_t> entry_node_;
  void recordEntries(const Llo& llo);
};

}  // namespace microsim
