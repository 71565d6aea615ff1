#pragma once
// The recorder thread: drains the ring the haptic thread fills with every tick
// (HapticSinks::record) and appends it to the session file, flushing at least every
// flush_period_ns so that a killed session loses at most that much. It also derives
// the session's events from the ticks: start, pause, resume, fault, fault-cleared,
// dropped (a gap in the tick numbers: the ring was full), over-limit (the force went
// over the touched tissue's limit), critical-contact (the tool touched a critical
// structure: the vessel), tool (another instrument taken up), reset (the scene put back to its start) and end; and it
// writes the events other threads tell it (hide and show, from the console).
// The haptic thread never waits for it: when the disk stalls the ring fills, and the
// haptic thread drops and counts ticks (cuts go through the scene buffer, apart).
// start()/stop() and stats() are for the thread that owns the session (main).
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "rt/haptic_loop.h"
#include "rt/record/session_file.h"
#include "scene/tissue.h"

namespace microsim {

struct RecorderConfig {
  int64_t flush_period_ns = 250'000'000;       // a kill loses at most this (plus one write)
  // For the events the metrics flag (over-limit, critical-contact): each tissue's force
  // limit and whether it is critical. nullptr: those events are not written.
  const TissueTable* tissues = nullptr;
  std::atomic<int64_t>* stall_until_ns = nullptr;  // tests: the "disk" blocks until then (CLOCK_MONOTONIC)
  std::vector<std::string> tool_names;  // for the "tool" event's detail: the scenario's tools
};

struct RecorderStats {
  uint64_t ticks_written = 0, events_written = 0, flushes = 0, gaps = 0, ticks_missing = 0;
  double cpu_seconds = 0.0;    // the recorder thread's CPU time
  double max_write_ms = 0.0;   // the longest append + flush
  std::string error;           // the first write error (recording stopped there); empty when none
};

class Recorder {
 public:
  Recorder(SessionTickRing& ring, SessionWriter& writer, RecorderConfig cfg);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void start();  // allocates its batch buffers, starts the thread
  // Drains what is left in the ring (after the haptic thread has stopped), writes the
  // "end" event, flushes and joins.
  void stop();
  const RecorderStats& stats() const noexcept { return stats_; }  // after stop()
  // An event seen outside the haptic thread (a structure hidden or shown), at session
  // time time_ns and haptic tick `tick`; written with the next batch. Any thread but the
  // haptic one (takes a lock, allocates).
  void noteEvent(int64_t time_ns, uint64_t tick, const std::string& kind, const std::string& detail = {});

 private:
  void run();
  void drain(bool final_pass);
  void noteEvents(const SessionTick& t);
  void write(bool force_flush);
  SessionTickRing& ring_;
  SessionWriter& writer_;
  RecorderConfig cfg_;
  RecorderStats stats_;
  std::vector<SessionTick> batch_;
  std::vector<SessionEvent> events_;
  std::mutex noted_mutex_;
  std::vector<SessionEvent> noted_;  // from noteEvent, under noted_mutex_
  bool have_last_ = false, failed_ = false, over_limit_ = false;
  SessionTick last_;
  int64_t last_flush_ns_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace microsim
