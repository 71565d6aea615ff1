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
#include "rt/sim/scenario.h"
#include "scene/fluid/operating_field.h"
#include "scene/llo.h"
#include "scene/tissue.h"
#include "scene/metrics.h"
#include "scene/scoring.h"

namespace microsim {

struct ReplayOptions {
  double speed = 0.0;   // 0: as fast as it goes; else times real time (0.25 .. 8)
  double from_s = 0.0;  // pace from this session time on (the state before it is rebuilt at full speed)
  std::function<void(double done_s, double total_s)> on_progress;  // about every 1000 ticks
  std::string audio_out;  // write the session's sound here (WAV, on the session's clock)
};

struct ReplayResult {
  SessionMeta meta;
  std::optional<SessionSummary> recorded;  // absent for a session that did not end cleanly
  uint64_t ticks = 0, recorded_ticks = 0;
  uint64_t ticks_differing = 0;            // ticks whose outputs (tool, force, cut) differ from the record's
  int64_t first_difference_tick = -1;
  uint64_t gaps = 0;                       // places where the recording dropped ticks (then it cannot be exact)
  double audio_seconds = 0.0;              // written to ReplayOptions::audio_out
  std::string llo_checksum;
  Score score;                   // score.score: the metrics' composite
  SessionMetrics metrics;
  std::vector<SessionMetrics> metric_windows;
  std::vector<std::string> tissue_names;  // labels 0..kMetricLabels-1
  uint64_t edits = 0;
  std::vector<SessionEvent> events;  // as recorded
  // The operating field as the replay left it (when the scenario has one).
  bool field = false;
  FieldMetrics field_metrics;
  std::string field_checksum;
  // The field is compared where the recording kept its checksum (sessions recorded
  // before the field was made did not).
  bool fieldMatches() const noexcept {
    return !recorded || recorded->final_field_checksum.empty() || recorded->final_field_checksum == field_checksum;
  }
  bool matches() const noexcept {
    return recorded && ticks_differing == 0 && llo_checksum == recorded->final_llo_checksum && score.score == recorded->score &&
           fieldMatches();
  }
};

ReplayResult replaySession(const std::string& path, const ReplayOptions& opts = {});

// "Take over from here": the state a recorded session had reached at session time
// at_s (every tick up to it run through the same haptic step), for a trainee to go on
// from live (SimOptions::take_over_from). A recording that was itself taken over from
// another is followed back to its origin. Throws InputError naming the file.
struct BranchPoint {
  Scenario scenario;               // as recorded
  TissueTable tissues;
  Llo llo;                         // after the last tick at or before at_s
  LabelCounts initial{};           // the scan's labels before any cut
  glm::dvec3 tool_scene_mm{0.0};   // where the tool was
  std::string llo_checksum;
  double at_s = 0.0;
  uint64_t ticks = 0;              // ticks run to get there
  SessionMeta meta;                // the recording's
};
BranchPoint branchPoint(const std::string& path, double at_s, int depth = 0);

}  // namespace microsim
