#pragma once
// The pieces replay and take-over share (rt/sim/replay.cpp, rt/sim/replay_player.cpp):
// where a recorded session started, and its ticks as the haptic step's inputs.
// Setup-time work on the calling thread; throws InputError naming the recording.
#include <string>

#include "rt/haptic_loop.h"
#include "rt/record/session_file.h"
#include "rt/sim/scenario.h"
#include "scene/llo.h"
#include "scene/scoring.h"
#include "scene/tissue.h"

namespace microsim {

// The recorded device's capabilities; the reports come from the record, not from here.
class RecordedDevice final : public Probe {
 public:
  explicit RecordedDevice(const SessionMeta& m) {
    caps_.name = m.device_name;
    caps_.max_force_n = m.max_force_n;
    caps_.max_stiffness_n_per_mm = m.max_stiffness_n_per_mm;
  }
  void open() override {}
  const ProbeCapabilities& capabilities() const noexcept override { return caps_; }
  IoStatus read(ProbeState&, int64_t) noexcept override { return IoStatus::kNoData; }
  IoStatus write(const ProbeCommand&) noexcept override { return IoStatus::kOk; }
  void setSafe() noexcept override {}

 private:
  ProbeCapabilities caps_;
};

// Where a recording's session started: its scenario and tissues as recorded, and the
// LLO it began from (the scan, or, for a session taken over from another recording,
// that recording's state at the branch), checked against the recorded checksum.
struct ReplayStart {
  Scenario scenario;
  TissueTable tissues;
  Llo llo;
  LabelCounts initial{};  // the scan's labels before anyone cut (the score's reference)
  bool has_start_tool = false;
  glm::dvec3 start_tool_mm{0.0};
};
ReplayStart replayStartOf(const SessionRecording& rec, const std::string& path, int depth = 0);

// The haptic loop's config for replaying the recording from that start.
HapticConfig replayConfigFor(const SessionMeta& m, const ReplayStart& st);
// One recorded tick's inputs, as the live tick took them.
TickInput inputOf(const SessionTick& t, const SessionMeta& m);
// The end of a replay: ticks, checksum, score and metrics from the loop that ran it
// over `llo`.
struct ReplayResult;
// The operating field as the replay left it into res, and the composite with its blood loss.
void finishReplayField(ReplayResult& res, const OperatingField& field, const ScoringConfig& scoring);
void finishReplay(ReplayResult& res, const HapticLoop& loop, const MetricsAccumulator& metrics, const ReplayStart& st,
                  const Llo& llo, uint64_t edits);
// The tick's outputs, compared bit for bit.
bool sameOutputs(const SessionTick& a, const SessionTick& b);

}  // namespace microsim
