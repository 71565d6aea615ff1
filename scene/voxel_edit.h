#pragma once
// The voxel-editing steps that cutting (scene/cutting.cpp) and the instruments' wear
// (scene/instruments/wear.cpp) share: opening a voxel for writing (splitting a mean
// leaf down to a brick where needed, and telling `changes` what to re-upload), and
// refreshing each touched brick's statistics once at the end. noexcept; allocation-free
// when `changes` is null.
#include <algorithm>
#include <cstdint>

#include "scene/cutting.h"
#include "scene/llo.h"

namespace microsim {

class VoxelEditor {
 public:
  VoxelEditor(Llo& llo, CutChanges* changes) noexcept : llo_(llo), changes_(changes) {}
  ~VoxelEditor() { flush(); }
  VoxelEditor(const VoxelEditor&) = delete;
  VoxelEditor& operator=(const VoxelEditor&) = delete;

  struct Voxel {
    uint8_t* sample = nullptr;
    uint8_t* label = nullptr;
    uint32_t brick = kNoBrick;
    uint32_t index = 0;  // within the brick
  };
  // Makes voxel (x, y, z) writable. kWhite: nothing stored there; pool-full statuses stop the edit.
  EditStatus open(int x, int y, int z, Voxel& v) noexcept {
    const int s = llo_.meta().brick_log2, m = llo_.brickEdge() - 1;
    const uint32_t before = llo_.leafAtCell(x >> s, y >> s, z >> s);
    const bool was_mean = before != kNoNode && llo_.node(before).kind == NodeKind::kMean;
    uint32_t leaf = kNoNode;
    const EditStatus st = llo_.ensureBrickAt(x, y, z, &leaf, &onSplit, this);
    if (st != EditStatus::kOk) return st;
    if (was_mean && changes_) changes_->converted.push_back(leaf);
    const LloNode& n = llo_.node(leaf);
    v.index = uint32_t(((size_t(z & m) << s) + size_t(y & m)) << s | size_t(x & m));
    v.brick = n.brick;
    v.sample = llo_.brickSamples(n.brick) + v.index;
    v.label = llo_.brickLabels(n.brick) + v.index;
    add(leaf);
    return EditStatus::kOk;
  }
  void flush() noexcept {
    for (int i = 0; i < n_; ++i) llo_.refreshBrickStats(list_[i]);
    n_ = 0;
  }

 private:
  static void onSplit(void* ctx, uint32_t node) {
    auto* e = static_cast<VoxelEditor*>(ctx);
    if (e->changes_) e->changes_->split_roots.push_back(e->llo_.node(node).key);
  }
  void add(uint32_t leaf) noexcept {
    for (int i = 0; i < n_; ++i)
      if (list_[i] == leaf) return;
    if (n_ == kMax) flush();
    list_[n_++] = leaf;
    if (changes_ && std::find(changes_->leaves.begin(), changes_->leaves.end(), leaf) == changes_->leaves.end())
      changes_->leaves.push_back(leaf);
  }
  static constexpr int kMax = 64;
  Llo& llo_;
  CutChanges* changes_;
  uint32_t list_[kMax];
  int n_ = 0;
};

}  // namespace microsim
