#include "render/display_order.h"

#include <algorithm>

namespace microsim {
namespace {

uint32_t cellIndex(const Llo& llo, const LloNode& n) {
  const glm::ivec3 c = llo.nodeOrigin(n) >> llo.meta().brick_log2;
  const uint32_t e = uint32_t(llo.cellsPerAxis());
  return (uint32_t(c.z) * e + uint32_t(c.y)) * e + uint32_t(c.x);
}

bool contains(CodeKey outer, CodeKey inner) {
  if (inner.level() < outer.level()) return false;
  const int s = inner.level() - outer.level();
  return (inner.x() >> s) == outer.x() && (inner.y() >> s) == outer.y() && (inner.z() >> s) == outer.z();
}

}  // namespace

void DisplayOrder::emit(const Llo& llo, uint32_t node, int view_class, std::vector<Entry>& out) {
  // Iterative depth-first walk; the stack is bounded by 8 * depth.
  uint32_t stack[8 * (CodeKey::kMaxLevel + 1)];
  int top = 0;
  stack[top++] = node;
  while (top > 0) {
    const uint32_t i = stack[--top];
    const LloNode& n = llo.node(i);
    if (n.kind == NodeKind::kMean || n.kind == NodeKind::kBrick) {
      out.push_back({i, cellIndex(llo, n)});
    } else if (n.kind == NodeKind::kInterior) {
      // Push nearest first so that the farthest pops first.
      for (int k = 7; k >= 0; --k) {
        const uint32_t c = n.children[k ^ view_class];
        if (c != kNoNode) stack[top++] = c;
      }
    }
  }
}

void DisplayOrder::rebuild(const Llo& llo) {
  for (int c = 0; c < 8; ++c) {
    arrays_[size_t(c)].clear();
    arrays_[size_t(c)].reserve(llo.nodeCount());
    emit(llo, 0, c, arrays_[size_t(c)]);
  }
  recordEntries(llo);
}

void DisplayOrder::recordEntries(const Llo& llo) {
  const size_t cells = size_t(llo.cellsPerAxis()) * size_t(llo.cellsPerAxis()) * size_t(llo.cellsPerAxis());
  entry_node_.assign(cells, kNoNode);
  for (const Entry& en : arrays_[0]) entry_node_[en.cell] = en.node;
}

bool DisplayOrder::replaceSubtrees(const Llo& llo, std::span<const CodeKey> roots_in) {
  const size_t cells = size_t(llo.cellsPerAxis()) * size_t(llo.cellsPerAxis()) * size_t(llo.cellsPerAxis());
  const int cell_level = llo.meta().tree_log2 - llo.meta().brick_log2;
  const uint32_t ce = uint32_t(llo.cellsPerAxis());
  constexpr uint32_t kNone = 0xffffffffu;
  // A one-cell leaf replaced by a leaf in the same node slot (the pools hand back the
  // slot just freed) leaves every array as it is: the usual dLLO step.
  std::vector<CodeKey> roots;
  for (CodeKey r : roots_in) {
    if (r.level() == cell_level) {
      const uint32_t node = llo.leafAtCell(int(r.x()), int(r.y()), int(r.z()));
      if (node != kNoNode && node == entry_node_[(r.z() * ce + r.y()) * ce + r.x()] && llo.node(node).key == r) continue;
    }
    roots.push_back(r);
  }
  if (roots.empty()) return true;
  for (int round = 0;; ++round) {
    // Drop roots nested in other roots.
    std::sort(roots.begin(), roots.end(), [](CodeKey a, CodeKey b) { return a.level() < b.level(); });
    std::vector<CodeKey> kept;
    for (CodeKey r : roots) {
      bool inside = false;
      for (CodeKey k : kept) inside = inside || contains(k, r);
      if (!inside) kept.push_back(r);
    }
    roots.swap(kept);
    for (CodeKey r : roots)
      if (r.level() == 0) {
        rebuild(llo);
        return false;
      }
    // Stamp every cell under each root.
    stamp_.assign(cells, kNone);
    for (uint32_t ri = 0; ri < roots.size(); ++ri) {
      const CodeKey r = roots[ri];
      const int s = cell_level - r.level();
      const uint32_t e = 1u << s;
      for (uint32_t z = r.z() << s; z < (r.z() << s) + e; ++z)
        for (uint32_t y = r.y() << s; y < (r.y() << s) + e; ++y)
          std::fill_n(stamp_.begin() + long((z * ce + y) * ce + (r.x() << s)), e, ri);
    }
    // A root with no old leaves under it has no place yet in the arrays: widen it.
    std::vector<uint8_t> seen(roots.size(), 0);
    for (const Entry& en : arrays_[0])
      if (stamp_[en.cell] != kNone) seen[stamp_[en.cell]] = 1;
    bool widened = false;
    for (size_t ri = 0; ri < roots.size(); ++ri)
      if (!seen[ri]) {
        roots[ri] = roots[ri].parent();
        widened = true;
      }
    if (!widened) break;
  }
  // Splice: the first old entry inside a root emits the root's new leaves; the rest of
  // that root's old entries are skipped.
  std::vector<Entry> out;
  std::vector<uint8_t> done(roots.size());
  for (int c = 0; c < 8; ++c) {
    std::vector<Entry>& arr = arrays_[size_t(c)];
    out.clear();
    out.reserve(arr.size() + 64);
    std::fill(done.begin(), done.end(), 0);
    for (const Entry& en : arr) {
      const uint32_t ri = stamp_[en.cell];
      if (ri == kNone) {
        out.push_back(en);
      } else if (!done[ri]) {
        done[ri] = 1;
        const uint32_t node = llo.find(roots[ri]);
        if (node != kNoNode) emit(llo, node, c, out);
      }
    }
    arr.swap(out);
  }
  recordEntries(llo);
  return true;
}

void DisplayOrder::perspective(const Llo& llo, glm::dvec3 eye, std::vector<uint32_t>& out) {
  uint32_t stack[8 * (CodeKey::kMaxLevel + 1)];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const uint32_t i = stack[--top];
    const LloNode& n = llo.node(i);
    if (n.kind == NodeKind::kMean || n.kind == NodeKind::kBrick) {
      out.push_back(i);
    } else if (n.kind == NodeKind::kInterior) {
      const glm::dvec3 centre = glm::dvec3(llo.nodeOrigin(n)) + 0.5 * double(llo.nodeEdge(n));
      // High child is farther when the eye is on the low side of the split plane.
      const int far = (eye.x < centre.x ? 1 : 0) | (eye.y < centre.y ? 2 : 0) | (eye.z < centre.z ? 4 : 0);
      for (int k = 7; k >= 0; --k) {
        const uint32_t c = n.children[k ^ far];
        if (c != kNoNode) stack[top++] = c;
      }
    }
  }
}

}  // namespace microsim
