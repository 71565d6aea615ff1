#include "rt/field_loop.h"

#include <chrono>

#include "devices/clock.h"

namespace microsim {

FieldLoop::FieldLoop(SceneBuffer& buffer, const Llo& start, const TissueTable& tissues, const FieldConfig& cfg,
                     size_t worn_bricks)
    : buffer_(buffer), field_(std::make_unique<OperatingField>(start, tissues, cfg, worn_bricks)) {
  buffer_.enableField();
}

FieldLoop::~FieldLoop() { stop(); }

void FieldLoop::start() {
  if (thread_.joinable()) return;
  stop_.store(false, std::memory_order_relaxed);
  thread_ = std::thread([this] { run(); });
}

void FieldLoop::stop() {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_relaxed);
  thread_.join();
  drain();
}

void FieldLoop::drain() {
  CutRecord r;
  while (buffer_.consumeFromField(r)) {
    records_++;
    if (r.kind != CutRecord::kField) {
      field_->apply(r);
      continue;
    }
    const int64_t t0 = monotonicNs();
    field_->apply(r);
    picture_.publish(field_->picture(), field_->pictureVersion());
    metrics_.publish(field_->metrics());
    suction_fluid_.publish(field_->suctionInFluid());
    step_us_.add(double(monotonicNs() - t0) * 1e-3);
  }
}

void FieldLoop::run() {
  while (!stop_.load(std::memory_order_relaxed)) {
    drain();
    // A step is due every 20 ms of session time: look again well inside that.
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace microsim
