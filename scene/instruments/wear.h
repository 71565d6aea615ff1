#pragma once
// Removal by an instrument's law (scene/instruments/instrument.h), exactly: each voxel
// keeps the fraction of its material that is left, to 1/2^24, so that amounts far
// under one intensity unit accumulate and are never rounded up. The time to remove a
// voxel depends on its tissue and the instrument, never on the scan's intensity; the
// intensity drawn falls in proportion to the material left, and a voxel whose material
// is gone loses its label.
//
// The voxels an instrument touches are those of removable tissue whose centres lie
// within the record's radius (the tip's radius plus one voxel: the layer under a tip
// resting on the iso-surface) of its centre. For the drill the record carries the
// volume the whole contact removes this tick, K * F * v * dt / H0, spread evenly over
// the n voxels touched and divided by each one's hardness: Archard's law per contact
// element, so that on one tissue the material removed is exactly K * F * v * dt / H
// until a voxel runs out (what it lacks is not carried to the others).
//
// Both copies of the LLO (haptic and render) keep a MaterialField and apply the same
// records in the same order, so that they stay identical.
#include <cstdint>
#include <vector>

#include "scene/cutting.h"
#include "scene/llo.h"
#include "scene/tissue.h"

namespace microsim {

class MaterialField {
 public:
  // Room for `worn_bricks` bricks with partly worn voxels (setup: allocates).
  MaterialField(const Llo& llo, size_t worn_bricks);
  MaterialField(const MaterialField&) = delete;
  MaterialField& operator=(const MaterialField&) = delete;
  // Forgets every partly worn voxel (a session reset): noexcept, no allocation.
  void clear() noexcept;
  // The packed state of brick b's voxels (intensity at first wear << 24 | material
  // left in 1/2^24; 0: not worn yet), or nullptr when no room is left. noexcept.
  uint32_t* brick(uint32_t b) noexcept;
  // The fraction of voxel `index` of LLO brick b that is left (1: not worn). noexcept.
  double left(uint32_t b, uint32_t index) const noexcept {
    if (b >= index_.size() || index_[b] == kNoBrick) return 1.0;
    const uint32_t w = state_[size_t(index_[b]) * voxels_ + index];
    return w == 0 ? 1.0 : double(w & kFull) / double(kFull);
  }
  size_t wornBricks() const noexcept { return used_; }
  size_t capacity() const noexcept { return capacity_; }
  static constexpr uint32_t kFull = (1u << 24) - 1;

 private:
  size_t voxels_ = 0, capacity_ = 0, used_ = 0;
  std::vector<uint32_t> index_;  // per LLO brick slot: its slot here, or kNoBrick
  std::vector<uint32_t> state_;
};

// Applies one record of law kAbrasive or kAspirate (CutRecord::law) to llo and its
// field. Allocation-free when `changes` is null. Returns kBrickPoolFull when the LLO's
// or the field's room runs out (what was applied stays applied, on every copy alike).
[[nodiscard]] EditStatus wearSphere(Llo& llo, MaterialField& field, const TissueTable& tissues, const CutRecord& cut,
                                    RemovalCounts& counts, CutChanges* changes = nullptr) noexcept;

// Any record: kRemoveAll through carveSphere, a law through wearSphere (field may be
// null only for kRemoveAll records; a law record without one is refused with kOk and
// no change).
[[nodiscard]] EditStatus applyCut(Llo& llo, MaterialField* field, const TissueTable& tissues, const CutRecord& cut,
                                  RemovalCounts& counts, CutChanges* changes = nullptr) noexcept;

}  // namespace microsim
