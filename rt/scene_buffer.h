#pragma once
// The lock-free scene buffer between the haptic and render threads. Neither side
// ever waits for the other:
//   - edits: every CutRecord, in order, through a bounded SPSC ring sized for a
//     minute of continuous cutting at 1 kHz, so a 10 s render stall loses nothing;
//     the haptic thread checks for room before it cuts, so an edit is never made that
//     cannot be sent (cutting pauses instead, and that is counted);
//   - tool: the newest tool pose and force through a triple buffer;
//   - field (when enabled): the same cuts and resets again, with the operating field's
//     kField steps among them, through a second ring of the same size to the field
//     thread (rt/field_loop.h), which keeps its own copy. Room means room in both.
#include <atomic>
#include <cstdint>
#include <memory>

#include "devices/lockfree/latest_value.h"
#include "devices/lockfree/spsc_ring.h"
#include "scene/cutting.h"

namespace microsim {

struct ToolState {
  double tool_scene_mm[3] = {};    // the tool drawn (proxy)
  double device_scene_mm[3] = {};  // the device mapped into the scene
  double force_scene_n[3] = {};    // commanded, after clamping
  double axis_scene[3] = {0.0, 0.0, 1.0};  // the shaft's direction, tip to handle, as the contact uses it
  uint64_t tick = 0;
  int64_t time_ns = 0;
  uint32_t buttons = 0;
  uint8_t safe = 0;        // probe in its safe state (zero force)
  uint8_t fault = 0;       // IoStatus of the last fault
  uint8_t pool_full = 0;   // cutting stopped: the LLO's spare pools are used up
  uint8_t in_contact = 0;
  uint8_t tool = 0;        // the instrument in hand (index into the scenario's tools)
};

class SceneBuffer {
 public:
  static constexpr size_t kDefaultEditCapacity = 60 * 1000;  // one minute at 1 kHz (~2.3 MiB)
  explicit SceneBuffer(size_t edit_capacity = kDefaultEditCapacity) : edits_(edit_capacity) {}
  // Before the haptic thread starts: the field's ring too (setup: allocates).
  void enableField() { field_ = std::make_unique<SpscRing<CutRecord>>(edits_.capacity()); }
  bool fieldEnabled() const noexcept { return field_ != nullptr; }

  // Haptic thread. Room for a cut and a field step in every ring.
  bool hasRoomFromHaptic() const noexcept { return edits_.freeSlots() > 0 && (!field_ || field_->freeSlots() > 1); }
  [[nodiscard]] bool publishEditFromHaptic(const CutRecord& r) noexcept {
    if (!edits_.tryPush(r)) return false;
    sent_.fetch_add(1, std::memory_order_relaxed);
    if (field_ && !field_->tryPush(r)) field_lost_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  // A kField record: to the field's ring only (false: no field; full, it is counted lost).
  bool publishFieldFromHaptic(const CutRecord& r) noexcept {
    if (!field_) return false;
    if (field_->tryPush(r)) return true;
    field_lost_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // Records the field's ring could not take (the field no longer follows the session).
  uint64_t fieldLost() const noexcept { return field_lost_.load(std::memory_order_relaxed); }
  void publishToolFromHaptic(const ToolState& t) noexcept { tool_.publish(t); }

  // Render thread.
  [[nodiscard]] bool consumeEditFromRender(CutRecord& r) noexcept {
    if (!edits_.tryPop(r)) return false;
    applied_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  bool consumeToolFromRender(ToolState& t) noexcept { return tool_.read(t); }

  // Field thread: every record in the haptic thread's order.
  [[nodiscard]] bool consumeFromField(CutRecord& r) noexcept { return field_ && field_->tryPop(r); }

  uint64_t editsSent() const noexcept { return sent_.load(std::memory_order_relaxed); }
  uint64_t editsConsumed() const noexcept { return applied_.load(std::memory_order_relaxed); }

 private:
  SpscRing<CutRecord> edits_;
  std::unique_ptr<SpscRing<CutRecord>> field_;
  LatestValue<ToolState> tool_;
  std::atomic<uint64_t> sent_{0}, applied_{0}, field_lost_{0};
};

}  // namespace microsim
