#pragma once
// The operating field's thread: it takes every record from the scene buffer's field
// ring in the haptic thread's order and applies it to the field (scene/fluid/), which
// steps at the kField records, 50 times a second of session time, however the frames
// go. After each step it publishes the field's picture (for the renderer) and its
// metrics (for the console), newest first, never waiting. Off the haptic thread, which
// only pushes records; its own LLO copy follows the cuts.
// Setup (constructor, start) allocates; the thread allocates as the field grows; any
// thread may read the live values.
#include <atomic>
#include <memory>
#include <thread>

#include "devices/lockfree/latest_value.h"
#include "rt/histogram.h"
#include "rt/latest_picture.h"
#include "rt/scene_buffer.h"
#include "scene/fluid/operating_field.h"

namespace microsim {

class FieldLoop {
 public:
  // `start`: the session's starting LLO (kept by reference). Enables the buffer's field ring.
  FieldLoop(SceneBuffer& buffer, const Llo& start, const TissueTable& tissues, const FieldConfig& cfg, size_t worn_bricks);
  ~FieldLoop();
  FieldLoop(const FieldLoop&) = delete;
  FieldLoop& operator=(const FieldLoop&) = delete;

  void start();
  // Joins the thread, then applies what is still in the ring (call after the haptic
  // thread has stopped, so that the field ends where the session did).
  void stop();

  // Render thread: the newest picture.
  LatestPicture<FieldVoxel>& picture() noexcept { return picture_; }
  // Any thread: the newest metrics (false until the first step).
  bool metricsLive(FieldMetrics& out) noexcept { return metrics_.read(out); }
  // The haptic thread's: the aspirator's mouth in fluid, 0..1, for its sound.
  LatestValue<double>& suctionInFluid() noexcept { return suction_fluid_; }
  // After stop() (or before start()).
  const OperatingField& field() const noexcept { return *field_; }
  uint64_t records() const noexcept { return records_; }
  const Histogram& stepUs() const noexcept { return step_us_; }  // a kField step's work [us]

 private:
  void run();
  void drain();
  SceneBuffer& buffer_;
  std::unique_ptr<OperatingField> field_;
  LatestPicture<FieldVoxel> picture_;
  LatestValue<FieldMetrics> metrics_;
  LatestValue<double> suction_fluid_;
  Histogram step_us_{200000};
  uint64_t records_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace microsim
