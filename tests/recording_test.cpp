// Session recordings: the HDF5 file, the recorder thread, and replay against the live
// session (rt/record, rt/sim/replay).
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "rt/record/recorder.h"
#include "rt/record/replay_probe.h"
#include "rt/record/session_file.h"
#include "rt/sim/replay.h"
#include "rt/sim/simulator.h"
#include "scene/error.h"
#include "tests/gl_test_support.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

const std::string kConfig = std::string(MICROSIM_SOURCE_DIR) + "/config";

SessionMeta someMeta() {
  SessionMeta m;
  m.software_version = "test";
  m.trainee = "trainee 'quoted' \"id\"; DROP TABLE";
  m.scenario_json = "{}";
  m.device = "sim";
  m.device_name = "simulated probe";
  m.max_force_n = 8.0;
  m.volume = "phantom:64";
  for (int a = 0; a < 3; ++a) {
    m.dims[a] = 64 + a;
    m.spacing_mm[a] = 0.5 * (a + 1);
  }
  m.initial_llo_checksum = "0123456789abcdef";
  m.start_monotonic_ns = 123456789;
  return m;
}

SessionSummary summaryOf(uint64_t ticks, uint64_t recorded, uint64_t dropped = 0) {
  SessionSummary s;
  s.ticks = ticks;
  s.recorded_ticks = recorded;
  s.dropped_ticks = dropped;
  return s;
}

SessionTick someTick(uint64_t i) {
  SessionTick t;
  t.tick = i;
  t.time_ns = int64_t(i) * 1000000 + 17;
  t.dt_ns = 1000000;
  t.device_mm[0] = 0.1 * double(i);
  t.force_n[2] = -0.25 * double(i % 7);
  t.buttons = uint32_t(i & 3);
  t.flags = uint8_t(kTickCutEnabled | kTickEditRoom | (i % 2 ? kTickPaused : 0));
  return t;
}

TEST(SessionFile, EveryFieldRoundTripsAndTheSummaryIsWrittenAtClose) {
  test::TempDir dir;
  const std::string path = dir.file("s.h5");
  {
    SessionWriter w(path, someMeta());
    std::vector<SessionTick> ticks;
    for (uint64_t i = 0; i < 3000; ++i) ticks.push_back(someTick(i));
    w.append(std::span(ticks).first(1000));
    w.flush();
    w.append(std::span(ticks).subspan(1000));
    const SessionEvent e[] = {makeEvent(5, 0, "start"), makeEvent(900, 900, "fault", "disconnected")};
    w.appendEvents(e);
    // Before close: the file opens (as a SWMR reader) and has no summary yet.
    w.flush();
    const SessionRecording partial = readSession(path);
    EXPECT_FALSE(partial.summary);
    EXPECT_EQ(partial.ticks.size(), 3000u);
    SessionSummary s;
    s.ticks = 3000;
    s.recorded_ticks = 3000;
    s.final_llo_checksum = "fedcba9876543210";
    s.score = 42.5;
    w.close(s);
  }
  const SessionRecording r = readSession(path);
  EXPECT_EQ(r.meta.trainee, someMeta().trainee);  // as given, quotes and all
  EXPECT_EQ(r.meta.dims[2], 66);
  EXPECT_EQ(r.meta.spacing_mm[1], 1.0);
  EXPECT_EQ(r.meta.start_monotonic_ns, 123456789);
  ASSERT_TRUE(r.summary);
  EXPECT_EQ(r.summary->final_llo_checksum, "fedcba9876543210");
  EXPECT_EQ(r.summary->score, 42.5);
  ASSERT_EQ(r.ticks.size(), 3000u);
  for (uint64_t i : {0ull, 999ull, 1000ull, 2999ull}) {
    const SessionTick want = someTick(i);
    EXPECT_EQ(std::memcmp(&r.ticks[i], &want, sizeof want), 0) << "tick " << i;
  }
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_STREQ(r.events[1].kind, "fault");
  EXPECT_STREQ(r.events[1].detail, "disconnected");
  EXPECT_EQ(fileChecksum(path).size(), 8u);
}

TEST(SessionFile, TruncatedCorruptOrForeignFilesAreRefusedNamingTheFile) {
  test::TempDir dir;
  const std::string good = dir.file("good.h5");
  {
    SessionWriter w(good, someMeta());
    std::vector<SessionTick> ticks;
    for (uint64_t i = 0; i < 5000; ++i) ticks.push_back(someTick(i));
    w.append(ticks);
    w.close(summaryOf(5000, 5000));
  }
  auto refused = [](const std::string& path) {
    try {
      readSession(path);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  const auto size = std::filesystem::file_size(good);
  for (double keep : {0.0, 0.001, 0.3, 0.6, 0.95}) {
    const std::string cut = dir.file("cut" + std::to_string(int(keep * 1000)) + ".h5");
    std::filesystem::copy_file(good, cut);
    std::filesystem::resize_file(cut, uintmax_t(double(size) * keep));
    EXPECT_TRUE(refused(cut)) << "kept " << keep;
  }
  std::ofstream(dir.file("text.h5")) << "not an HDF5 file at all";
  EXPECT_TRUE(refused(dir.file("text.h5")));
  EXPECT_TRUE(refused(dir.file("missing.h5")));
  // Every byte of the file flipped in turn, a stride apart: refused or read, never a crash.
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  int refusals = 0;
  for (size_t at = 0; at < bytes.size(); at += bytes.size() / 97 + 1) {
    std::string bad = bytes;
    bad[at] = char(bad[at] ^ 0x5a);
    const std::string p = dir.file("flip.h5");
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bad;
    try {
      readSession(p);
    } catch (const InputError&) {
      ++refusals;
    }
  }
  EXPECT_GT(refusals, 50);  // HDF5's checksums and deflate's catch most flips
}

TEST(Recorder, DrainsTheRingAndMarksDroppedTicksAndPauses) {
  test::TempDir dir;
  const std::string path = dir.file("r.h5");
  SessionWriter w(path, someMeta());
  SessionTickRing ring(100);
  std::atomic<int64_t> stall{0};
  Recorder rec(ring, w, RecorderConfig{.flush_period_ns = 20'000'000, .stall_until_ns = &stall});
  rec.start();
  uint64_t pushed = 0;
  for (uint64_t i = 0; i < 400; ++i) {
    if (i == 150) i = 160;  // ten ticks the haptic thread could not push
    SessionTick t = someTick(i);
    t.flags = uint8_t(i >= 200 && i < 250 ? kTickPaused : 0);
    ASSERT_TRUE(test::eventually([&] { return ring.tryPush(t); }));
    ++pushed;
  }
  rec.stop();
  EXPECT_EQ(rec.stats().ticks_written, pushed);
  EXPECT_EQ(rec.stats().ticks_missing, 10u);
  EXPECT_TRUE(rec.stats().error.empty()) << rec.stats().error;
  w.close(summaryOf(400, pushed, 10));
  const SessionRecording r = readSession(path);
  std::vector<std::string> kinds;
  for (const SessionEvent& e : r.events) kinds.push_back(std::string(e.kind) + "@" + std::to_string(e.tick));
  EXPECT_EQ(kinds, (std::vector<std::string>{"start@0", "dropped@160", "pause@200", "resume@250", "end@399"}));
}

// A phantom scenario with a scripted trainee, a disconnect and dropped reports.
struct FaultyScenario {
  test::TempDir dir;
  std::string path;
  FaultyScenario() {
    std::ofstream(dir.file("probe.json")) << R"({"faults": {"disconnects": [[0.4, 0.2]], "drop_probability": 0.05},
      "waypoints": [{"position_mm": [100, 100, 230]},
                    {"position_mm": [100, 100, 180], "speed_mm_s": 100, "cut": true},
                    {"position_mm": [110, 96, 170], "speed_mm_s": 20, "cut": true, "dwell_s": 0.3},
                    {"position_mm": [100, 100, 230], "speed_mm_s": 200}]})";
    path = dir.file("faulty.json");
    std::ofstream(path) << R"({"name": "faulty", "tissues": ")" << kConfig << R"(/tissues.json", "tf": ")" << kConfig
                        << R"(/tf/opaque.json", "tool": {"kind": "probe", "radius_mm": 3}, "spare_nodes": 8192, "spare_bricks": 4096,
      "variants": [{"volume": "phantom:64", "probe_script": ")"
                        << dir.file("probe.json") << R"(",
        "microscope": {"target_mm": [100, 100, 175], "elevation_deg": 80, "distance_mm": 120, "width": 64, "height": 64},
        "supervisor": {"width": 64, "height": 64}}]})";
  }
};

TEST(Replay, ASessionWithFaultsAndAPauseReplaysBitForBit) {
  test::glContext();
  FaultyScenario sc;
  SessionControl control;
  SimOptions o;
  o.scenario = sc.path;
  o.headless = true;
  o.realtime.enable = false;
  o.record_path = sc.dir.file("live.h5");
  o.trainee = "t-1";
  o.control = &control;
  // The instructor pauses the session for a while, mid-cut.
  o.on_progress = [&](const LiveFigures& f) { control.paused.store(f.seconds > 1.0 && f.seconds < 1.4); };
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
    EXPECT_EQ(t.force_n[0] * t.force_n[0] + t.force_n[1] * t.force_n[1] + t.force_n[2] * t.force_n[2], 0.0);
  }
  EXPECT_GT(paused, 200u);

  // The same motion as a probe for another run: it ends when the recording does.
  SimOptions again = o;
  again.device = "replay:" + o.record_path;
  again.record_path.clear();
  again.control = nullptr;
  again.on_progress = nullptr;
  const SimResult second = runSimulation(again);
  EXPECT_GT(second.edits_sent, 50u);
  EXPECT_NE(second.probe_name.find("replay of"), std::string::npos);
}

TEST(Replay, ATenSecondDiskStallDropsRecordingTicksButNoCut) {
  test::glContext();
  FaultyScenario sc;
  std::atomic<int64_t> stall{0};
  SimOptions o;
  o.scenario = sc.path;
  o.headless = true;
  o.realtime.enable = false;
  o.loop_script = true;
  o.seconds = 13.0;
  o.record_path = sc.dir.file("stalled.h5");
  o.record_stall_until_ns = &stall;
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
  // The haptic thread kept its period: it never waited for the recorder.
  EXPECT_GT(double(res.haptic.ticks), 0.8 * res.seconds * 1000.0);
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
