// Replay against the live session: a whole simulated session recorded, replayed bit
// for bit, and a disk stall that drops recording ticks but no cut (rt/sim/replay).
#include <gtest/gtest.h>

#include <chrono>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>

#include "rt/record/session_file.h"
#include "rt/sim/replay.h"
#include "rt/sim/replay_player.h"
#include "rt/sim/simulator.h"
#include "scene/error.h"
#include "scene/llo_checksum.h"
#include "tests/gl_test_support.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

const std::string kConfig = std::string(MICROSIM_SOURCE_DIR) + "/config";

std::string lloChecksumOfScenario(const std::string& path) { return lloChecksum(loadScenarioLlo(loadScenario(path))); }

// A phantom scenario with a scripted trainee, a disconnect and dropped reports.
struct FaultyScenario {
  test::TempDir dir;
  std::string path;
  FaultyScenario() {
    std::ofstream(dir.file("instruments.json")) << R"({"instruments": {
      "ablator": {"law": "ablate", "look": "probe", "radius_mm": 3, "min_radius_mm": 1, "max_radius_mm": 10}}})";
    // The cut goes on well past 1 s (a dwell of 1.5 s), so that a session taken over
    // at 1 s still has cutting left however late a slow start-up (ASan on a loaded
    // host) let the first ticks come.
    std::ofstream(dir.file("probe.json")) << R"({"faults": {"disconnects": [[0.4, 0.2]], "drop_probability": 0.05},
      "waypoints": [{"position_mm": [100, 100, 230]},
                    {"position_mm": [100, 100, 180], "speed_mm_s": 100, "cut": true},
                    {"position_mm": [110, 96, 170], "speed_mm_s": 20, "cut": true, "dwell_s": 1.5},
                    {"position_mm": [100, 100, 230], "speed_mm_s": 200}]})";
    path = dir.file("faulty.json");
    std::ofstream(path) << R"({"name": "faulty", "tissues": ")" << kConfig << R"(/tissues.json", "tf": ")" << kConfig
                        << R"(/tf/opaque.json", "instruments": ")" << dir.file("instruments.json")
                        << R"(", "tool": {"kind": "ablator", "radius_mm": 3}, "spare_nodes": 8192, "spare_bricks": 4096,
      "variants": [{"volume": "phantom:64", "probe_script": ")"
                        << dir.file("probe.json") << R"(",
        "microscope": {"target_mm": [100, 100, 175], "elevation_deg": 80, "distance_mm": 120, "width": 64, "height": 64},
        "supervisor": {"width": 64, "height": 64}}]})";
  }
  // A headless run of it, recorded to `file` in its folder.
  SimOptions recordedRun(const std::string& file) const {
    SimOptions o;
    o.scenario = path;
    o.headless = true;
    o.realtime.enable = false;
    o.record_path = dir.file(file);
    return o;
  }
  // That run, done, its recording written whole.
  SimResult recorded(const std::string& file) const {
    const SimResult r = runSimulation(recordedRun(file));
    EXPECT_TRUE(r.recording && r.recording->error.empty()) << file;
    return r;
  }
};

TEST(Replay, ASessionWithFaultsAndAPauseReplaysBitForBit) {
  test::glContext();
  FaultyScenario sc;
  SessionControl control;
  SimOptions o = sc.recordedRun("live.h5");
  o.trainee = "t-1";
  o.control = &control;
  // The instructor pauses the session mid-cut, for at least 0.3 s. Once a frame the
  // switch goes to the haptic thread, so the pause is held from the frame that set it
  // until a frame 0.3 s later, however slow the frames (ASan's are).
  double paused_at = -1.0;
  o.on_frame = [&](const FrameView& f, ControlQueue&) {
    if (paused_at < 0.0 && f.seconds > 0.7) {
      paused_at = f.seconds;
      control.paused.store(true);
    } else if (paused_at >= 0.0 && f.seconds >= paused_at + 0.3) {
      control.paused.store(false);
    }
  };
  const SimResult live = runSimulation(o);
  ASSERT_TRUE(live.recording);
  EXPECT_TRUE(live.recording->error.empty()) << live.recording->error;
  EXPECT_EQ(live.recording->dropped_ticks, 0u);
  EXPECT_EQ(live.recording->ticks_written, live.haptic.ticks);
  EXPECT_EQ(live.haptic.fault_episodes[size_t(IoStatus::kDisconnected)], 1u);
  EXPECT_GT(live.edits_sent, 100u);
  EXPECT_EQ(live.edits_lost, 0u);
  EXPECT_EQ(live.haptic.allocations_after_start, 0u) << "recording allocated on the haptic thread";

  const ReplayResult r = replaySession(o.record_path);
  ASSERT_TRUE(r.recorded);
  EXPECT_EQ(r.ticks, live.haptic.ticks);
  EXPECT_EQ(r.ticks_differing, 0u) << "first at tick " << r.first_difference_tick;
  EXPECT_EQ(r.llo_checksum, live.llo_checksum);
  EXPECT_EQ(r.recorded->final_llo_checksum, live.llo_checksum);
  EXPECT_EQ(r.score.score, live.score.score);
  EXPECT_EQ(r.score.tumour_removed_fraction, live.score.tumour_removed_fraction);
  EXPECT_EQ(r.edits, live.edits_sent);
  EXPECT_TRUE(r.matches());
  // The metrics from the recording are the live session's, window by window.
  EXPECT_EQ(r.metrics.composite, live.metrics.composite);
  EXPECT_EQ(r.metrics.path_length_mm, live.metrics.path_length_mm);
  EXPECT_EQ(r.metrics.over_limit_s, live.metrics.over_limit_s);
  EXPECT_GT(live.metrics.path_length_mm, 10.0);
  EXPECT_GT(live.metrics.cut_activations, 0u);
  ASSERT_EQ(r.metric_windows.size(), live.metric_windows.size());
  for (size_t i = 0; i < r.metric_windows.size(); ++i)
    EXPECT_EQ(r.metric_windows[i].composite, live.metric_windows[i].composite) << "window " << i;
  // The score is the composite of docs/METRICS.md, from the session's own metrics and
  // the scenario's references (the defaults here).
  const ScoringConfig w;
  const SessionMetrics& lm = live.metrics;
  const double ratio = lm.healthy_removed_mm3 / std::max(lm.tumour_removed_mm3, live.voxel_mm3);  // no vessel cut here
  EXPECT_EQ(lm.removed_mm3[kLabelVessel], 0.0);
  EXPECT_NEAR(live.score.score,
              100.0 * lm.tumour_removed_fraction / (1.0 + ratio / w.harm_ratio_ref) / (1.0 + lm.over_limit_s / w.over_limit_budget_s) /
                  (1.0 + double(lm.critical_contacts) / w.contact_budget) *
                  (1.0 - w.efficiency_share + w.efficiency_share * lm.efficiency / 100.0),
              1e-9);

  const SessionRecording rec = readSession(o.record_path);
  EXPECT_EQ(rec.meta.trainee, "t-1");
  std::vector<std::string> kinds;
  for (const SessionEvent& e : rec.events) kinds.push_back(e.kind);
  for (const char* k : {"start", "fault", "fault-cleared", "pause", "resume", "end"})
    EXPECT_NE(std::find(kinds.begin(), kinds.end(), k), kinds.end()) << k;
  // While paused the probe was safe: no force, no cut.
  size_t paused = 0;
  for (const SessionTick& t : rec.ticks) {
    if (!(t.flags & kTickPaused)) continue;
    ++paused;
    EXPECT_TRUE(t.flags & kTickSafe);
    EXPECT_FALSE(t.flags & kTickCutSent);
    EXPECT_EQ(t.force_scene_n[0] * t.force_scene_n[0] + t.force_scene_n[1] * t.force_scene_n[1] + t.force_scene_n[2] * t.force_scene_n[2], 0.0);
  }
  EXPECT_GT(paused, 200u);

  // Moved away from the files its scenario names, the recording may not reach back for
  // them (they lie outside its folder, the config folder and /usr/share) unless told to.
  std::filesystem::create_directory(sc.dir.file("elsewhere"));
  const std::string moved = sc.dir.file("elsewhere/live.h5");
  std::filesystem::copy_file(o.record_path, moved);
  try {
    (void)replaySession(moved);
    ADD_FAILURE() << "a recording reached outside its folder";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("probe_script"), std::string::npos) << what;
    EXPECT_NE(what.find("--allow-outside-paths"), std::string::npos) << what;
  }

  // The same motion as a probe for another run: it ends when the recording does.
  SimOptions again = o;
  again.device = "replay:" + o.record_path;
  again.record_path.clear();
  again.control = nullptr;
  again.on_progress = nullptr;
  again.on_frame = nullptr;
  const SimResult second = runSimulation(again);
  EXPECT_GT(second.edits_sent, 50u);
  EXPECT_NE(second.probe_name.find("replay of"), std::string::npos);
}

// "Take over from here": a second session goes on from the first one's state mid-cut,
// names where it branched from, and replays bit for bit through that origin.
TEST(Replay, ASessionTakenOverFromAReplayGoesOnFromThatStateAndReplaysExactly) {
  test::glContext();
  FaultyScenario sc;
  const SimOptions o = sc.recordedRun("first.h5");
  const SimResult first = sc.recorded("first.h5");
  ASSERT_TRUE(first.recording);
  // Mid-cut, wherever that fell: 0.2 s after the first cut was sent, at a tick where the
  // probe was not in its safe state and the tool touched (a slow start-up, as under
  // ASan on a loaded host, moves every time; a branch taken while the scripted
  // disconnect held the probe safe puts the tool where the device was, in the bone).
  const SessionRecording first_rec = readSession(o.record_path);
  double first_cut_s = -1.0, branch_s = -1.0;
  for (const SessionTick& t : first_rec.ticks) {
    const double ts = double(t.time_ns) * 1e-9;
    if (first_cut_s < 0.0 && (t.flags & kTickCutSent)) first_cut_s = ts;
    if (first_cut_s >= 0.0 && ts >= first_cut_s + 0.2 && !(t.flags & kTickSafe) && (t.flags & kTickInContact)) {
      branch_s = ts;
      break;
    }
  }
  ASSERT_GT(branch_s, 0.0) << "the first session never cut in contact";
  const BranchPoint at = branchPoint(o.record_path, branch_s);
  uint64_t upto = 0;  // the recorded ticks at or before it: exactly the ones run to get there
  for (const SessionTick& t : first_rec.ticks) upto += double(t.time_ns) * 1e-9 <= branch_s ? 1 : 0;
  EXPECT_EQ(at.ticks, upto);
  EXPECT_NE(at.llo_checksum, lloChecksumOfScenario(sc.path)) << "by then the first session had cut";

  SimOptions take = o;
  take.scenario.clear();  // the recording's own
  take.take_over_from = o.record_path;
  take.take_over_at_s = branch_s;
  take.record_path = sc.dir.file("second.h5");
  take.trainee = "t-2";
  const SimResult second = runSimulation(take);
  ASSERT_TRUE(second.recording && second.recording->error.empty()) << second.recording->error;
  EXPECT_GT(second.edits_sent, 0u);
  const SessionRecording rec = readSession(take.record_path);
  EXPECT_EQ(rec.meta.branched_from, std::filesystem::absolute(o.record_path).string());
  EXPECT_EQ(rec.meta.branched_at_s, branch_s);
  EXPECT_EQ(rec.meta.initial_llo_checksum, at.llo_checksum);
  // The tool starts where the first session left it, not where the device is.
  ASSERT_FALSE(rec.ticks.empty());
  const SessionTick& t0 = rec.ticks.front();
  EXPECT_LT(glm::length(glm::dvec3(t0.tool_scene_mm[0], t0.tool_scene_mm[1], t0.tool_scene_mm[2]) - at.tool_scene_mm), 1.0);

  const ReplayResult r = replaySession(take.record_path);
  EXPECT_EQ(r.ticks_differing, 0u) << "first at tick " << r.first_difference_tick;
  EXPECT_EQ(r.llo_checksum, second.llo_checksum);
  EXPECT_EQ(r.score.score, second.score.score);
  EXPECT_TRUE(r.matches());
  // A branch point past the end, and a recording that is not there, are refused.
  EXPECT_THROW(branchPoint(o.record_path, 1e6), InputError);
  EXPECT_THROW(branchPoint(sc.dir.file("none.h5"), 1.0), InputError);
}

// The timeline, driven through its controls as the keys drive it: seek on, seek back
// (the view is put back to the start and the ticks run again), pause, speed. However it
// was scrubbed, the replay ends bit for bit where the session did, and the view's own
// LLO with it.
TEST(Replay, TheTimelineScrubsBothWaysPausesAndStillEndsWhereTheSessionDid) {
  test::glContext();
  FaultyScenario sc;
  const SimResult live = sc.recorded("live.h5");
  ASSERT_TRUE(live.recording);

  // Session times are the ticks' own: the first one may come well after 0 where the
  // start-up is slow (ASan, a loaded host), so the marks are taken from it.
  const double t0 = double(readSession(live.recording->path).ticks.front().time_ns) * 1e-9;
  ReplayControl ctl;
  ctl.paused.store(true);  // from the start: nothing moves but what a seek runs
  ReplayPlayerOptions p;
  p.headless = true;
  p.speed = 4.0;
  p.control = &ctl;
  // Each step waits for what the last one asked to have happened, never for a frame
  // count or a time, so that a slow machine only makes it slower: a seek has happened
  // when it was taken and the position has stopped moving (paused, the run a seek makes
  // stops at the last tick before its mark, wherever that lies).
  int stage = 0, still = 0, settled = 0;
  double paused_at = -1.0, last_at = -1.0;
  bool held = true, gave_up = false;
  double gave_up_at = 0.0, gave_up_seek = 0.0;
  std::chrono::steady_clock::time_point stage_from = std::chrono::steady_clock::now();
  const auto arrived = [&](const ReplayControl& c, double lo, double hi) {
    const double at = c.position_s.load();
    settled = c.seek_s.load() < 0.0 && at == last_at && at >= lo && at <= hi ? settled + 1 : 0;
    last_at = at;
    return settled >= 5;
  };
  p.on_frame = [&](ReplayControl& c) {
    const double at = c.position_s.load();
    const int was = stage;
    if (stage == 0) {
      c.seek_s.store(t0 + 1.2);  // on, at full speed, still paused
      stage = 1;
    } else if (stage == 1 && arrived(c, t0 + 1.0, t0 + 1.2 + 1e-6)) {
      c.seek_s.store(t0 + 0.3);  // back: the view starts again from the first tick
      stage = 2;
    } else if (stage == 2 && arrived(c, t0, t0 + 0.3 + 1e-6)) {
      paused_at = at;  // paused, it stays
      stage = 3;
    } else if (stage == 3) {
      held = held && at == paused_at;
      if (++still == 10) {
        c.speed.store(8.0);
        c.paused.store(false);
        stage = 4;
      }
    } else if (stage < 3 && std::chrono::steady_clock::now() - stage_from > std::chrono::seconds(120)) {
      // Never got there (two minutes: a guard, not a measure): let the replay run out,
      // so that the test fails rather than hangs.
      gave_up = true;
      gave_up_at = at;
      gave_up_seek = c.seek_s.load();
      c.paused.store(false);
      stage = 5;
    }
    if (stage != was) {
      settled = 0;
      stage_from = std::chrono::steady_clock::now();
    }
  };
  const ReplayPlayerResult r = playReplay(live.recording->path, p);
  EXPECT_FALSE(gave_up) << "stage " << stage << " never settled (at " << gave_up_at << " s, seek " << gave_up_seek
                        << ", first tick " << t0 << " s)";
  EXPECT_EQ(stage, 4);
  EXPECT_EQ(r.seeks_forward, 1u);
  EXPECT_EQ(r.seeks_back, 1u);
  EXPECT_TRUE(held) << "the pause held the timeline";
  EXPECT_TRUE(ctl.finished.load());
  EXPECT_EQ(r.replay.ticks_differing, 0u) << "first at " << r.replay.first_difference_tick;
  EXPECT_EQ(r.replay.llo_checksum, live.llo_checksum);
  EXPECT_EQ(r.render_llo_checksum, live.llo_checksum) << "the view after the backward seek";
  EXPECT_EQ(r.replay.score.score, live.score.score);
  EXPECT_TRUE(r.replay.matches());
}

TEST(Replay, ATenSecondDiskStallDropsRecordingTicksButNoCut) {
  test::glContext();
  FaultyScenario sc;
  std::atomic<int64_t> stall{0};
  SimOptions o = sc.recordedRun("stalled.h5");
  o.loop_script = true;
  o.seconds = 13.0;
  o.test.record_stall_until_ns = &stall;
  bool armed = false;
  o.on_progress = [&](const LiveFigures&) {
    if (!armed) stall.store(monotonicNs() + 10'000'000'000);
    armed = true;
  };
  const SimResult res = runSimulation(o);
  ASSERT_TRUE(res.recording);
  const RecordingInfo& info = *res.recording;
  EXPECT_TRUE(info.error.empty()) << info.error;
  EXPECT_EQ(res.edits_lost, 0u);
  EXPECT_EQ(res.edits_sent, res.edits_applied);
  // The ring holds 5 s: about 5 of the 10 stalled seconds were dropped, and counted.
  EXPECT_GT(info.dropped_ticks, 2000u);
  EXPECT_EQ(info.dropped_ticks + info.ticks_written, res.haptic.ticks);
  EXPECT_EQ(res.haptic.allocations_after_start, 0u);
  // The haptic thread never waited for the recorder: had it, the 10 of 13 s stalled
  // would have left it under a quarter of its ticks. (Its period figures, with
  // recording on and off, are in docs/BENCHMARKS.md: no timed assertion here.)
  EXPECT_GT(double(res.haptic.ticks), 0.5 * res.seconds * 1000.0);
  const SessionRecording rec = readSession(o.record_path);
  ASSERT_TRUE(rec.summary);
  EXPECT_EQ(rec.summary->dropped_ticks, info.dropped_ticks);
  bool dropped_event = false;
  for (const SessionEvent& e : rec.events) dropped_event |= std::string(e.kind) == "dropped";
  EXPECT_TRUE(dropped_event);
  // Its replay knows it cannot be exact.
  const ReplayResult r = replaySession(o.record_path);
  EXPECT_GT(r.gaps, 0u);
  EXPECT_FALSE(r.matches());
}

}  // namespace
}  // namespace microsim
