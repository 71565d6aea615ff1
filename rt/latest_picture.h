#pragma once
// The newest of a growing list (the operating field's picture) from one writer thread to
// one reader thread: a triple buffer of vectors. Neither side waits for the other; the
// reader gets a whole list, the newest published, and may keep reading it until its next
// take(). The writer copies into its back slot, which allocates only while the list
// outgrows the slot (so not for the haptic thread: the field thread writes it).
#include <atomic>
#include <cstdint>
#include <vector>

namespace microsim {

template <typename T>
class LatestPicture {
 public:
  // Writer thread.
  void publish(const std::vector<T>& v, uint64_t version) {
    slot_[back_].items.assign(v.begin(), v.end());
    slot_[back_].version = version;
    back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex;
  }
  // Reader thread: the newest list (the same one again when nothing new came).
  const std::vector<T>& take(uint64_t* version = nullptr) noexcept {
    if (middle_.load(std::memory_order_relaxed) & kFresh) front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    if (version) *version = slot_[front_].version;
    return slot_[front_].items;
  }

 private:
  static constexpr uint32_t kFresh = 4, kIndex = 3;
  struct Slot {
    std::vector<T> items;
    uint64_t version = 0;
  };
  Slot slot_[3];
  alignas(64) std::atomic<uint32_t> middle_{1};
  alignas(64) uint32_t back_ = 0;
  alignas(64) uint32_t front_ = 2;
};

}  // namespace microsim
