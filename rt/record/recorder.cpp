#include "rt/record/recorder.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace microsim {
namespace {

constexpr size_t kBatchRows = 4096;
constexpr auto kIdleSleep = std::chrono::milliseconds(10);

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

}  // namespace

Recorder::Recorder(SessionTickRing& ring, SessionWriter& writer, RecorderConfig cfg) : ring_(ring), writer_(writer), cfg_(cfg) {}

Recorder::~Recorder() {
  if (thread_.joinable()) stop();
}

void Recorder::start() {
  batch_.reserve(kBatchRows);
  events_.reserve(64);
  last_flush_ns_ = monotonicNs();
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void Recorder::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void Recorder::run() {
  const double cpu0 = threadCpuSeconds();
  while (!stop_.load(std::memory_order_acquire)) {
    // The "disk" stalls: nothing is taken from the ring, which fills.
    if (cfg_.stall_until_ns && monotonicNs() < cfg_.stall_until_ns->load(std::memory_order_relaxed)) {
      std::this_thread::sleep_for(kIdleSleep);
      continue;
    }
    drain(false);
    std::this_thread::sleep_for(kIdleSleep);
  }
  drain(true);
  stats_.cpu_seconds = threadCpuSeconds() - cpu0;
}

void Recorder::drain(bool final_pass) {
  SessionTick t;
  while (ring_.tryPop(t)) {
    noteEvents(t);
    if (!failed_) batch_.push_back(t);
    if (batch_.size() >= kBatchRows) write(false);
  }
  {
    const std::lock_guard<std::mutex> lock(noted_mutex_);
    events_.insert(events_.end(), noted_.begin(), noted_.end());
    noted_.clear();
  }
  if (final_pass && have_last_) events_.push_back(makeEvent(last_.time_ns, last_.tick, "end"));
  const bool due = monotonicNs() - last_flush_ns_ >= cfg_.flush_period_ns;
  if (final_pass || due) write(true);
}

void Recorder::noteEvents(const SessionTick& t) {
  if (!have_last_) {
    events_.push_back(makeEvent(t.time_ns, t.tick, "start"));
    if (t.tick != 0) {
      stats_.gaps++;
      stats_.ticks_missing += t.tick;
      events_.push_back(makeEvent(t.time_ns, t.tick, "dropped", std::to_string(t.tick) + " ticks before"));
    }
  } else {
    if (t.tick != last_.tick + 1) {
      const uint64_t missing = t.tick - last_.tick - 1;
      stats_.gaps++;
      stats_.ticks_missing += missing;
      events_.push_back(makeEvent(t.time_ns, t.tick, "dropped", std::to_string(missing) + " ticks"));
    }
    if (t.events & kTickReset) events_.push_back(makeEvent(t.time_ns, t.tick, "reset"));
    if (t.tool != last_.tool)
      events_.push_back(makeEvent(t.time_ns, t.tick, "tool",
                                  std::to_string(t.tool) + " " +
                                      (t.tool < cfg_.tool_names.size() ? cfg_.tool_names[t.tool] : std::string())));
    const bool paused = t.flags & kTickPaused, was_paused = last_.flags & kTickPaused;
    if (paused != was_paused) events_.push_back(makeEvent(t.time_ns, t.tick, paused ? "pause" : "resume"));
    if (t.fault != last_.fault) {
      if (t.fault) events_.push_back(makeEvent(t.time_ns, t.tick, "fault", ioStatusName(IoStatus(t.fault))));
      else events_.push_back(makeEvent(t.time_ns, t.tick, "fault-cleared", ioStatusName(IoStatus(last_.fault))));
    }
  }
  // What the metrics flag, once per episode, so that an instructor can jump to each.
  if (cfg_.tissues && t.tissue != 0) {
    const TissueProps& p = (*cfg_.tissues)[t.tissue];
    const double f = std::sqrt(t.force_scene_n[0] * t.force_scene_n[0] + t.force_scene_n[1] * t.force_scene_n[1] + t.force_scene_n[2] * t.force_scene_n[2]);
    if (p.critical && (!have_last_ || last_.tissue != t.tissue))
      events_.push_back(makeEvent(t.time_ns, t.tick, "critical-contact", p.name));
    const bool over = p.force_limit_n > 0.0 && f > p.force_limit_n;
    if (over && !over_limit_) {
      char d[40];
      std::snprintf(d, sizeof d, "%s %.2f N (limit %.2f)", p.name.c_str(), f, p.force_limit_n);
      events_.push_back(makeEvent(t.time_ns, t.tick, "over-limit", d));
    }
    over_limit_ = over;
  } else {
    over_limit_ = false;
  }
  if (!have_last_ && (t.flags & kTickPaused)) events_.push_back(makeEvent(t.time_ns, t.tick, "pause"));
  if (!have_last_ && t.fault) events_.push_back(makeEvent(t.time_ns, t.tick, "fault", ioStatusName(IoStatus(t.fault))));
  last_ = t;
  have_last_ = true;
}

void Recorder::noteEvent(int64_t time_ns, uint64_t tick, const std::string& kind, const std::string& detail) {
  const std::lock_guard<std::mutex> lock(noted_mutex_);
  noted_.push_back(makeEvent(time_ns, tick, kind.c_str(), detail));
}

void Recorder::write(bool flush) {
  if (failed_) {
    batch_.clear();
    events_.clear();
    return;
  }
  const int64_t t0 = monotonicNs();
  try {
    writer_.append(batch_);
    writer_.appendEvents(events_);
    stats_.ticks_written += batch_.size();
    stats_.events_written += events_.size();
    if (flush) {
      writer_.flush();
      stats_.flushes++;
      last_flush_ns_ = monotonicNs();
    }
  } catch (const std::exception& e) {
    failed_ = true;  // keep draining the ring so that the haptic side is unaffected
    stats_.error = e.what();
  }
  batch_.clear();
  events_.clear();
  stats_.max_write_ms = std::max(stats_.max_write_ms, double(monotonicNs() - t0) * 1e-6);
}

}  // namespace microsim
