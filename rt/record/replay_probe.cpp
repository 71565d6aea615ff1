#include "rt/record/replay_probe.h"

#include "rt/record/session_file.h"
#include "scene/error.h"

namespace microsim {

ProbeState readingOf(const SessionTick& t) noexcept {
  ProbeState s;
  s.position_mm = {t.reading_device_mm[0], t.reading_device_mm[1], t.reading_device_mm[2]};
  s.velocity_mm_s = {t.reading_velocity_device_mm_s[0], t.reading_velocity_device_mm_s[1], t.reading_velocity_device_mm_s[2]};
  s.orientation = glm::dquat(t.reading_orientation_device[0], t.reading_orientation_device[1], t.reading_orientation_device[2], t.reading_orientation_device[3]);
  s.buttons = t.buttons;
  s.sequence = t.device_sequence;
  return s;
}

ReplayProbe::ReplayProbe(std::string path, bool loop) : path_(std::move(path)), loop_(loop) {}

void ReplayProbe::open() {
  SessionRecording rec = readSession(path_);
  if (rec.ticks.empty()) throw InputError(path_, "the recording holds no ticks to play");
  ticks_ = std::move(rec.ticks);
  caps_.name = "replay of " + path_ + " (" + rec.meta.device_name + ")";
  caps_.max_force_n = rec.meta.max_force_n;
  caps_.max_stiffness_n_per_mm = rec.meta.max_stiffness_n_per_mm;
  next_ = 0;
  finished_.store(false, std::memory_order_release);
}

IoStatus ReplayProbe::read(ProbeState& out, int64_t) noexcept {
  if (next_ >= ticks_.size()) {
    if (!loop_ || ticks_.empty()) {
      finished_.store(true, std::memory_order_release);
      return IoStatus::kNoData;
    }
    next_ = 0;
  }
  const SessionTick& t = ticks_[next_++];
  if (next_ == ticks_.size() && !loop_) finished_.store(true, std::memory_order_release);
  const IoStatus st = IoStatus(t.read_status);
  if (st == IoStatus::kOk) {
    out = readingOf(t);
    out.sequence = ++sequence_;  // increasing across loops
  }
  return st;
}

IoStatus ReplayProbe::write(const ProbeCommand& cmd) noexcept {
  last_force_ = clampForce(cmd.force_n, caps_.max_force_n);
  return IoStatus::kOk;
}

void ReplayProbe::setSafe() noexcept { last_force_ = glm::dvec3(0.0); }

double ReplayProbe::durationSeconds() const noexcept {
  return ticks_.empty() ? 0.0 : double(ticks_.back().time_ns) * 1e-9;
}

}  // namespace microsim
