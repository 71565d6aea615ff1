#include "scene/dllo.h"

#include <cstring>
#include <stdexcept>

namespace microsim {
namespace {
// Appends the subtree of `t` rooted at node i to `out` as replace nodes (preorder,
// children in order, bricks copied): what a dLLO carries for an octant B replaced, and
// what an undo carries for the octant it overwrote.
void appendSubtree(const Llo& t, uint32_t i, Dllo& out) {
  const LloNode& n = t.node(i);
  DlloNode d;
  d.key = n.key;
  d.op = DlloOp::kReplace;
  d.kind = n.kind;
  copyNodeStats(d, n);
  if (n.kind == NodeKind::kBrick) {
    d.brick = uint32_t(out.brick_count++);
    const size_t bv = t.brickVoxels();
    out.samples.insert(out.samples.end(), t.brickSamples(n.brick), t.brickSamples(n.brick) + bv);
    if (t.meta().has_labels) out.labels.insert(out.labels.end(), t.brickLabels(n.brick), t.brickLabels(n.brick) + bv);
  }
  if (n.kind == NodeKind::kInterior)
    for (int c = 0; c < 8; ++c)
      if (n.children[c] != kNoNode) d.child_mask |= uint8_t(1u << c);
  out.nodes.push_back(d);
  if (n.kind == NodeKind::kInterior)
    for (int c = 0; c < 8; ++c)
      if (n.children[c] != kNoNode) appendSubtree(t, n.children[c], out);
}


constexpr size_t kRecordBytes = 24;

NodeKind kindOf(const Llo& t, uint32_t i) {
  if (i == kNoNode) return NodeKind::kEmpty;
  return t.node(i).kind;
}
bool isLeaf(NodeKind k) { return k == NodeKind::kMean || k == NodeKind::kBrick; }

uint8_t voxelOf(const Llo& t, const LloNode& n, size_t i, bool label) {
  if (n.kind == NodeKind::kMean) return label ? n.label : n.mean;
  return label ? t.brickLabels(n.brick)[i] : t.brickSamples(n.brick)[i];
}

bool leavesEqual(const Llo& a, uint32_t ia, const Llo& b, uint32_t ib, int tol) {
  const LloNode& na = a.node(ia);
  const LloNode& nb = b.node(ib);
  if (na.kind == NodeKind::kMean && nb.kind == NodeKind::kMean)
    return na.label == nb.label && std::abs(int(na.mean) - int(nb.mean)) <= tol;
  // At least one brick: both are brick-sized; compare voxel by voxel.
  if (a.nodeEdge(na) != a.brickEdge()) return false;
  for (size_t i = 0; i < a.brickVoxels(); ++i) {
    if (std::abs(int(voxelOf(a, na, i, false)) - int(voxelOf(b, nb, i, false))) > tol) return false;
    if (voxelOf(a, na, i, true) != voxelOf(b, nb, i, true)) return false;
  }
  return true;
}

class Differ {
 public:
  Differ(const Llo& a, const Llo& b, int tol, Dllo& out) : a_(a), b_(b), tol_(tol), out_(out) {}

  // Returns 1 when B's octant is empty or removed from the dLLO (Table 1).
  int diff(uint32_t ia, uint32_t ib, CodeKey key) {
    const NodeKind ka = kindOf(a_, ia), kb = kindOf(b_, ib);
    const bool ea = ka == NodeKind::kEmpty, eb = kb == NodeKind::kEmpty;
    if (ea && eb) return 1;                                              // E E
    if (eb) {                                                            // L E, I E
      DlloNode c;
      c.key = key;
      c.op = DlloOp::kClear;
      c.kind = NodeKind::kEmpty;
      out_.nodes.push_back(c);
      out_.changed_octants++;
      return 0;
    }
    if (isLeaf(ka) && isLeaf(kb)) {                                      // L L
      if (leavesEqual(a_, ia, b_, ib, tol_)) return 1;
      replace(ib);
      out_.changed_octants++;
      return 0;
    }
    if (ea || isLeaf(ka) || isLeaf(kb)) {                                // E L, E I, L I, I L
      replace(ib);
      out_.changed_octants++;
      return 0;
    }
    // I I: recurse; drop this node if no child pair left anything.
    const size_t at = out_.nodes.size();
    DlloNode d;
    d.key = key;
    d.op = DlloOp::kDescend;
    d.kind = NodeKind::kInterior;
    out_.nodes.push_back(d);
    int empty_children = 0;
    uint8_t mask = 0;
    for (int c = 0; c < 8; ++c) {
      const int r = diff(a_.node(ia).children[c], b_.node(ib).children[c], key.child(c));
      if (r) ++empty_children;
      else mask |= uint8_t(1u << c);
    }
    if (empty_children == 8) {
      out_.nodes.resize(at);
      return 1;
    }
    out_.nodes[at].child_mask = mask;
    return 0;
  }

 private:
  void replace(uint32_t ib) { appendSubtree(b_, ib, out_); }

  const Llo& a_;
  const Llo& b_;
  int tol_;
  Dllo& out_;
};

class Applier {
 public:
  Applier(Llo& t, const Dllo& d, ApplyChanges* ch, Dllo* undo) : t_(t), d_(d), ch_(ch), undo_(undo) {}

  ApplyStatus run() {
    if (undo_) {
      undo_->nodes.clear();
      undo_->samples.clear();
      undo_->labels.clear();
      undo_->brick_count = 0;
      undo_->changed_octants = 0;
    }
    if (d_.nodes.empty()) return ApplyStatus::kOk;
    size_t cursor = 0;
    const ApplyStatus s = apply(kNoNode, 0, CodeKey::root(), cursor);
    if (s == ApplyStatus::kOk && cursor != d_.nodes.size()) return ApplyStatus::kMismatch;
    return s;
  }

 private:
  uint32_t target(uint32_t parent, int slot) const {
    if (parent == kNoNode) return t_.root().kind == NodeKind::kEmpty ? kNoNode : 0;
    return t_.node(parent).children[slot];
  }
  void setSlot(uint32_t parent, int slot, uint32_t v) {
    if (parent != kNoNode) t_.node(parent).children[slot] = v;
  }

  // The undo's record of what is about to be overwritten at `key`: the old subtree
  // rooted at node i as replace nodes (preorder, bricks copied), or a clear where the
  // octant was empty.
  void recordOld(uint32_t i, CodeKey key) {
    ++undo_->changed_octants;
    if (i == kNoNode) {
      DlloNode c;
      c.key = key;
      c.op = DlloOp::kClear;
      c.kind = NodeKind::kEmpty;
      undo_->nodes.push_back(c);
      return;
    }
    appendSubtree(t_, i, *undo_);
  }
  void freeSubtree(uint32_t i) {
    if (i == kNoNode) return;
    LloNode& n = t_.node(i);
    if (n.kind == NodeKind::kInterior)
      for (uint32_t c : n.children)
        if (c != kNoNode) freeSubtree(c);
    if (n.kind == NodeKind::kMean || n.kind == NodeKind::kBrick) t_.mapCells(i, true);
    if (n.kind == NodeKind::kBrick) t_.freeBrick(n.brick);
    if (i == 0) {
      n.kind = NodeKind::kEmpty;
      std::fill(std::begin(n.children), std::end(n.children), kNoNode);
    } else {
      t_.freeNode(i);
    }
  }

  ApplyStatus apply(uint32_t parent, int slot, CodeKey key, size_t& cursor) {
    if (cursor >= d_.nodes.size()) return ApplyStatus::kMismatch;
    const DlloNode& dn = d_.nodes[cursor++];
    if (!(dn.key == key)) return ApplyStatus::kMismatch;
    const uint32_t t = target(parent, slot);
    switch (dn.op) {
      case DlloOp::kDescend: {
        if (t == kNoNode || t_.node(t).kind != NodeKind::kInterior || dn.child_mask == 0) return ApplyStatus::kMismatch;
        if (undo_) {
          DlloNode u;
          u.key = key;
          u.op = DlloOp::kDescend;
          u.child_mask = dn.child_mask;
          undo_->nodes.push_back(u);
        }
        for (int c = 0; c < 8; ++c)
          if (dn.child_mask & (1u << c)) {
            const ApplyStatus s = apply(t, c, key.child(c), cursor);
            if (s != ApplyStatus::kOk) return s;
          }
        return ApplyStatus::kOk;
      }
      case DlloOp::kClear:
        if (t == kNoNode) return ApplyStatus::kMismatch;
        if (undo_) recordOld(t, key);
        freeSubtree(t);
        setSlot(parent, slot, kNoNode);
        if (ch_) {
          ch_->roots.push_back(key);
          ch_->border_roots.push_back(key);
        }
        return ApplyStatus::kOk;
      case DlloOp::kReplace: {
        // A leaf for a leaf: compare before the old one is freed, so that only the
        // neighbours that mirror a changed voxel get new borders.
        BorderChange borders;
        bool labels_differ = true;
        uint32_t old_brick = kNoBrick;
        const bool leaf_for_leaf = ch_ && leafForLeaf(t, dn, borders, labels_differ, old_brick);
        if (undo_) recordOld(t, key);
        freeSubtree(t);
        uint32_t built = kNoNode;
        const ApplyStatus s = build(parent == kNoNode, dn, key, cursor, built, borders);
        // Labels stay in place when the new brick took the old one's pool slot.
        if (ch_ && leaf_for_leaf && s == ApplyStatus::kOk && !labels_differ && old_brick != kNoBrick &&
            t_.node(built).brick == old_brick)
          ch_->borders.back().labels_in_place = true;
        setSlot(parent, slot, built);
        if (ch_) {
          ch_->roots.push_back(key);
          if (!leaf_for_leaf) ch_->border_roots.push_back(key);
        }
        return s;
      }
    }
    return ApplyStatus::kMismatch;
  }

  // Whether old node t and its replacement dn are both leaves; if so, `borders` gets
  // the borders their difference touches (and old_brick the old brick, if any).
  bool leafForLeaf(uint32_t t, const DlloNode& dn, BorderChange& borders, bool& labels_differ, uint32_t& old_brick) const {
    if (t == kNoNode) return false;
    const LloNode& old = t_.node(t);
    if (old.kind == NodeKind::kBrick && dn.kind == NodeKind::kBrick && dn.brick < d_.brick_count) {
      const size_t bv = t_.brickVoxels();
      borders = changedBorders(t_.brickSamples(old.brick), t_.brickLabels(old.brick),
                               d_.samples.data() + size_t(dn.brick) * bv,
                               d_.labels.empty() ? nullptr : d_.labels.data() + size_t(dn.brick) * bv, t_.brickEdge(),
                               &labels_differ);
      old_brick = old.brick;
      return true;
    }
    if (old.kind == NodeKind::kMean && dn.kind == NodeKind::kMean) {
      borders.samples = old.mean == dn.mean ? 0u : kAllBorders;
      borders.labels = old.label == dn.label ? 0u : kAllBorders;
      return true;
    }
    return false;
  }

  // Builds the replacement subtree whose top is dn (already consumed); a leaf at the
  // top gets `top` as its border change, every other leaf all borders.
  ApplyStatus build(bool is_root, const DlloNode& dn, CodeKey key, size_t& cursor, uint32_t& out,
                    BorderChange top = {}) {
    const int cell_level = t_.meta().tree_log2 - t_.meta().brick_log2;
    if (dn.op != DlloOp::kReplace || !(dn.key == key)) return ApplyStatus::kMismatch;
    if ((dn.kind == NodeKind::kBrick && key.level() != cell_level) || (dn.kind == NodeKind::kMean && key.level() > cell_level) ||
        (dn.kind == NodeKind::kInterior && (key.level() >= cell_level || dn.child_mask == 0)) || dn.kind == NodeKind::kEmpty)
      return ApplyStatus::kMismatch;
    const uint32_t i = is_root ? 0 : t_.allocNode();
    if (i == kNoNode) return ApplyStatus::kNodePoolFull;
    out = i;
    LloNode& n = t_.node(i);
    n.key = key;
    n.kind = dn.kind;
    copyNodeStats(n, dn);
    n.brick = kNoBrick;
    std::fill(std::begin(n.children), std::end(n.children), kNoNode);
    if (dn.kind == NodeKind::kBrick) {
      if (dn.brick >= d_.brick_count) return ApplyStatus::kMismatch;
      const uint32_t b = t_.allocBrick();
      if (b == kNoBrick) return ApplyStatus::kBrickPoolFull;
      t_.node(i).brick = b;
      const size_t bv = t_.brickVoxels();
      std::memcpy(t_.brickSamples(b), d_.samples.data() + size_t(dn.brick) * bv, bv);
      if (!d_.labels.empty()) std::memcpy(t_.brickLabels(b), d_.labels.data() + size_t(dn.brick) * bv, bv);
      else std::memset(t_.brickLabels(b), 0, bv);
      if (ch_) ch_->bricks_written++;
    }
    if (dn.kind == NodeKind::kInterior) {
      for (int c = 0; c < 8; ++c) {
        if (!(dn.child_mask & (1u << c))) continue;
        if (cursor >= d_.nodes.size()) return ApplyStatus::kMismatch;
        const DlloNode& cn = d_.nodes[cursor++];
        uint32_t child = kNoNode;
        const ApplyStatus s = build(false, cn, key.child(c), cursor, child);
        t_.node(i).children[c] = child;
        if (s != ApplyStatus::kOk) return s;
      }
    } else {
      t_.mapCells(i);
      if (ch_) {
        ch_->leaves.push_back(i);
        ch_->borders.push_back(top);
      }
    }
    return ApplyStatus::kOk;
  }

  Llo& t_;
  const Dllo& d_;
  ApplyChanges* ch_;
  Dllo* undo_;
};

}  // namespace

size_t Dllo::bytes() const noexcept { return nodes.size() * kRecordBytes + samples.size() + labels.size(); }

Dllo differenceLlo(const Llo& a, const Llo& b, int tolerance) {
  if (a.meta().tree_log2 != b.meta().tree_log2 || a.meta().brick_log2 != b.meta().brick_log2)
    throw std::invalid_argument("differenceLlo: the two LLOs have different geometry");
  Dllo d;
  Differ diff(a, b, tolerance, d);
  const uint32_t ra = a.root().kind == NodeKind::kEmpty ? kNoNode : 0;
  const uint32_t rb = b.root().kind == NodeKind::kEmpty ? kNoNode : 0;
  diff.diff(ra, rb, CodeKey::root());
  return d;
}

ApplyStatus applyDllo(Llo& working, const Dllo& d, ApplyChanges* changes, Dllo* undo) {
  return Applier(working, d, changes, undo).run();
}

}  // namespace microsim
