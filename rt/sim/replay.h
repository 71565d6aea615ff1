#pragma once
// Replaying a recorded session (microsim replay): the scan rebuilt from the
// recording's scenario (checked against the recorded starting LLO), then every
// recorded tick's inputs fed through the same haptic step (HapticLoop::step), on the
// calling thread. Nothing in the step reads the wall clock: times, periods, device
// reports and the console's switches all come from the record, so the final LLO and
// the score are bit for bit the live session's. Setup-time work: allocates, reads
// files, throws InputError naming the recording and what was wrong.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rt/record/session_file.h"
#include "scene/metrics.h"
#include "scene/scoring.h"

namespace microsim {

struct ReplayOptions {
  double speed = 0.0;   // 0: as fast as it goes; else times real time (0.25 .. 8)
  double from_s = 0.0;  // pace from this session time on (the state before it is rebuilt at full speed)
  std::function<void(double done_s, double total_s)> on_progress;  // about every 1000 ticks
};

struct ReplayResult {
  SessionMeta meta;
  std::optional<SessionSummary> recorded;  // absent for a session that did not end cleanly
  uint64_t ticks = 0, recorded_ticks = 0;
  uint64_t ticks_differing = 0;            // ticks whose outputs (tool, force, cut) differ from the record's
  int64_t first_difference_tick = -1;
  uint64_t gaps = 0;                       // places where the recording dropped ticks (then it cannot be exact)
  std::string llo_checksum;
  Score score;                   // score.score: the metrics' composite
  SessionMetrics metrics;
  std::vector<SessionMetrics> metric_windows;
  std::vector<std::string> tissue_names;  // labels 0..kMetricLabels-1
  uint64_t edits = 0;
  std::vector<SessionEvent> events;  // as recorded
  bool matches() const noexcept {
    return recorded && ticks_differing == 0 && llo_checksum == recorded->final_llo_checksum && score.score == recorded->score;
  }
};

ReplayResult replaySession(const std::string& path, const ReplayOptions& opts = {});

}  // namespace microsim
