#pragma once
// The render side's account of the edit stream from the haptic thread: which records
// never arrived (a gap in their sequence numbers) and which arrived but could not be
// applied to the render copy (its pools full). Either is an edit lost: the picture no
// longer shows what the trainee cut. Plain counters, render thread; noexcept, no
// allocation.
#include <cstdint>

#include "scene/cutting.h"
#include "scene/llo.h"

namespace microsim {

class EditLedger {
 public:
  // Each record taken from the stream, in order, with what applying it gave (kOk for a
  // reset, which is not applied as a cut).
  void onRecord(const CutRecord& r, EditStatus applied) noexcept {
    if (r.sequence > next_) gaps_ += r.sequence - next_;  // never sent, or dropped on the way
    if (r.sequence >= next_) next_ = r.sequence + 1;
    if (applied == EditStatus::kNodePoolFull || applied == EditStatus::kBrickPoolFull) ++failed_;
  }
  uint64_t gaps() const noexcept { return gaps_; }
  uint64_t failed() const noexcept { return failed_; }
  uint64_t lost() const noexcept { return gaps_ + failed_; }

 private:
  uint64_t next_ = 0, gaps_ = 0, failed_ = 0;
};

}  // namespace microsim
