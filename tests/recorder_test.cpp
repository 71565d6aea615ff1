// Session recordings: the HDF5 file and the recorder thread (rt/record). Threaded:
// also run under ThreadSanitizer.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "rt/record/recorder.h"
#include "rt/record/session_file.h"
#include "scene/error.h"
#include "tests/hostile_files.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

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
  t.reading_device_mm[0] = 0.1 * double(i);
  t.force_scene_n[2] = -0.25 * double(i % 7);
  t.buttons = uint32_t(i & 3);
  t.flags = uint8_t(kTickCutEnabled | kTickEditRoom | (i % 2 ? kTickPaused : 0));
  return t;
}

// A closed recording of `ticks` ticks, all recorded.
void writeSession(const std::string& path, uint64_t ticks) {
  SessionWriter w(path, someMeta());
  std::vector<SessionTick> all;
  for (uint64_t i = 0; i < ticks; ++i) all.push_back(someTick(i));
  w.append(all);
  w.close(summaryOf(ticks, ticks));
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
  writeSession(good, 5000);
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

TEST(SessionFile, ATableDeclaringMoreRowsThanTheFileStoresIsRefusedBeforeAllocating) {
  // A chunked table's extent is only declared: re-declared as 10^11 rows (10 TB of
  // ticks) in a file of a few kB, the reader sized its vector from it.
  test::TempDir dir;
  const std::string path = dir.file("huge.h5");
  writeSession(path, 100);
  test::redeclareRecordingRows(path, 100000000000ull);
  ASSERT_LT(std::filesystem::file_size(path), 1u << 20);
  try {
    (void)readSession(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("huge.h5: dataset ticks declares 100000000000 rows"), std::string::npos) << what;
  }
}

TEST(Recorder, DrainsTheRingAndMarksDroppedTicksAndPauses) {
  test::TempDir dir;
  const std::string path = dir.file("r.h5");
  SessionWriter w(path, someMeta());
  SessionTickRing ring(100);
  std::atomic<int64_t> stall{0};
  Recorder rec(ring, w, RecorderConfig{.flush_period_ns = 20'000'000, .stall_until_ns = &stall, .tool_names = {}});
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

TEST(Recorder, FlagsEachForceOverALimitAndEachTouchOfTheVesselOnce) {
  test::TempDir dir;
  const std::string path = dir.file("flags.h5");
  SessionWriter w(path, someMeta());
  SessionTickRing ring(1000);
  const TissueTable tissues;  // brain 0.35 N; the vessel critical, 0.2 N
  Recorder rec(ring, w, RecorderConfig{.tissues = &tissues, .tool_names = {}});
  rec.start();
  auto push = [&](uint64_t from, uint64_t to, uint8_t tissue, double force) {
    for (uint64_t i = from; i < to; ++i) {
      SessionTick t = someTick(i);
      t.flags = 0;
      t.tissue = tissue;
      t.force_scene_n[0] = 0.0;
      t.force_scene_n[1] = 0.0;
      t.force_scene_n[2] = force;
      ASSERT_TRUE(test::eventually([&] { return ring.tryPush(t); }));
    }
  };
  push(0, 10, kLabelBrain, 0.3);     // under the limit
  push(10, 20, kLabelBrain, 0.5);    // over: one event, not ten
  push(20, 30, kLabelBrain, 0.3);
  push(30, 40, kLabelBrain, 0.6);    // over again
  push(40, 50, kLabelVessel, 0.1);   // a touch of the vessel
  push(50, 55, 0, 0.0);
  push(55, 60, kLabelVessel, 0.25);  // another, over its limit too
  rec.stop();
  w.close(summaryOf(60, 60));
  std::vector<std::string> got;
  for (const SessionEvent& e : readSession(path).events) got.push_back(std::string(e.kind) + "@" + std::to_string(e.tick));
  EXPECT_EQ(got, (std::vector<std::string>{"start@0", "over-limit@10", "over-limit@30", "critical-contact@40",
                                           "critical-contact@55", "over-limit@55", "end@59"}));
}

}  // namespace
}  // namespace microsim
