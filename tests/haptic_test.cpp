#include <gtest/gtest.h>

#include <thread>

#include "devices/sim_probe.h"
#include "rt/alloc_count.h"
#include "rt/haptic_loop.h"
#include "scene/instruments/shape_contact.h"
#include "scene/instruments/wear.h"
#include "scene/llo_encode.h"
#include "scene/metrics.h"
#include "scene/phantom.h"
#include "scene/scoring.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

// The phantom (64^3, 3.125 mm voxels): head centre (100, 100, 100) mm, skin top near z = 188.
Llo phantomLlo() { return encodeLlo(makeCraniotomyPhantom(64), {8, 0.0, 0}, nullptr, 8192, 4096); }

ProbeScript script(const std::string& json) { return ProbeScript::parse(json, "test script"); }

// Down the z axis from above the head into the skull, cutting from 190 mm down.
const char* kIntoSkull = R"({"max_force_n": 2.0, "waypoints": [
  {"position_mm": [100, 100, 230]},
  {"position_mm": [100, 100, 160], "speed_mm_s": 40, "cut": true, "dwell_s": 10}]})";

HapticConfig quiet() {
  HapticConfig c;
  c.realtime.enable = false;  // unit tests: no scheduler changes
  c.instruments[0] = test::instrument("drill", 4.0);  // more than a voxel of this coarse phantom
  return c;
}

TEST(Contact, ProxyStaysOutsideSolidTissueAndPushesBack) {
  const Llo llo = phantomLlo();
  const TissueTable tissues;
  ShapeContact c(llo, tissues, ContactParams{3.0});
  const glm::dvec3 up(0, 0, 1);
  c.setShape({2.0, 1.0, 60.0});
  c.reset({100, 100, 240}, up);
  ContactResult r;
  for (int i = 0; i < 200; ++i) r = c.update({100, 100, 170}, {0, 0, 0}, up);  // device 20 mm into the head
  EXPECT_TRUE(r.in_contact);
  EXPECT_TRUE(c.clear(r.proxy_mm));
  EXPECT_GT(r.proxy_mm.z, 180.0);  // held at the skin
  EXPECT_GT(r.force_n.z, 0.0);     // pushing the device back out
  // The spring is not clamped here (the haptic loop clamps to the device): deeper, more.
  ContactResult deeper;
  for (int i = 0; i < 200; ++i) deeper = c.update({100, 100, 150}, {0, 0, 0}, up);
  EXPECT_NEAR(glm::length(deeper.force_n) / glm::length(deeper.proxy_mm - glm::dvec3(100, 100, 150)),
              glm::length(r.force_n) / glm::length(r.proxy_mm - glm::dvec3(100, 100, 170)), 1e-9);
  EXPECT_GT(glm::length(deeper.force_n), glm::length(r.force_n));
  // In free air there is no force.
  for (int i = 0; i < 200; ++i) r = c.update({100, 100, 230}, {0, 0, 0}, up);
  EXPECT_NEAR(glm::length(r.force_n), 0.0, 1e-9);
}

// A device that takes whatever force it is sent (no clamp of its own, unlike SimProbe),
// at a position and with buttons the test sets: what the loop commands is what it sees.
class ManualProbe final : public Probe {
 public:
  explicit ManualProbe(double max_force_n) {
    caps_.max_force_n = max_force_n;
    caps_.max_stiffness_n_per_mm = 3.0;
  }
  void open() override {}
  const ProbeCapabilities& capabilities() const noexcept override { return caps_; }
  IoStatus read(ProbeState& out, int64_t) noexcept override {
    out.position_mm = position_mm;
    out.buttons = buttons;
    out.sequence = ++sequence_;
    return IoStatus::kOk;
  }
  IoStatus write(const ProbeCommand& cmd) noexcept override {
    commanded_n = cmd.force_n;
    return IoStatus::kOk;
  }
  void setSafe() noexcept override { commanded_n = glm::dvec3(0.0); }
  glm::dvec3 position_mm{0.0}, commanded_n{0.0};
  uint32_t buttons = 0;

 private:
  ProbeCapabilities caps_;
  uint64_t sequence_ = 0;
};

TEST(Haptic, ForceIsClampedToTheDeviceLimit) {
  Llo llo = phantomLlo();
  const TissueTable tissues;
  SceneBuffer buf;
  ManualProbe probe(2.0);
  probe.position_mm = {100, 100, 230};  // above the head
  HapticLoop h(probe, llo, tissues, buf, quiet());
  h.setCutEnabled(false);
  double max_force = 0.0;
  for (int k = 0; k < 3000; ++k) {
    if (k >= 200) probe.position_mm.z = std::max(160.0, probe.position_mm.z - 0.05);  // 50 mm/s into the skull
    h.tick(int64_t(k) * 1000000, 1000000);
    max_force = std::max(max_force, glm::length(probe.commanded_n));
  }
  // 28 mm into bone at up to 3 N/mm asks for far more than 2 N: the loop sends 2 N.
  EXPECT_GT(max_force, 1.99);
  EXPECT_LE(max_force, 2.0 + 1e-9);
}

TEST(Haptic, TheClutchMovesTheDeviceWithoutMovingTheTool) {
  Llo llo = phantomLlo();
  const TissueTable tissues;
  SceneBuffer buf;
  ManualProbe probe(2.0);
  probe.position_mm = {100, 100, 240};  // in free air above the head
  HapticLoop h(probe, llo, tissues, buf, quiet());
  int64_t k = 0;
  ToolState t;
  auto run = [&](int ticks, glm::dvec3 step_mm) {
    for (int i = 0; i < ticks; ++i, ++k) {
      probe.position_mm += step_mm;
      h.tick(k * 1000000, 1000000);
    }
    ASSERT_TRUE(buf.consumeToolFromRender(t));
  };
  run(200, glm::dvec3(0.0));  // the force ramp after start
  EXPECT_NEAR(t.tool_scene_mm[0], 100.0, 1e-6);
  probe.buttons = kButtonClutch;  // hold the clutch and bring the device 20 mm back
  run(100, {-0.2, 0, 0});
  EXPECT_NEAR(t.tool_scene_mm[0], 100.0, 1e-6);  // the tool stayed
  EXPECT_NEAR(t.device_scene_mm[0], 100.0, 1e-6);
  EXPECT_EQ(glm::length(probe.commanded_n), 0.0);
  probe.buttons = 0;  // release, then move 5 mm: the tool goes on from where it was
  run(50, {0.1, 0, 0});
  EXPECT_NEAR(t.tool_scene_mm[0], 105.0, 1e-6);
  EXPECT_NEAR(probe.position_mm.x, 85.0, 1e-6);  // while the device itself is 15 mm short of it
}

TEST(Haptic, ADisconnectGivesZeroForceWithinOneTickAndIsReported) {
  Llo llo = phantomLlo();
  const TissueTable tissues;
  SceneBuffer buf;
  SimProbe probe(script(R"({"max_force_n": 5.0, "faults": {"disconnects": [[2.0, 0.5]]}, "waypoints": [
      {"position_mm": [100, 100, 230]}, {"position_mm": [100, 100, 175], "speed_mm_s": 40, "dwell_s": 10}]})"));
  probe.open();
  HapticLoop h(probe, llo, tissues, buf, quiet());
  for (int k = 0; k < 1999; ++k) h.tick(int64_t(k) * 1000000, 1000000, k == 1990 ? 250000 : 0);
  ASSERT_GT(glm::length(probe.lastForce()), 0.1);  // pressing on the skin
  h.tick(int64_t(2000) * 1000000, 1000000);        // first tick of the disconnect
  EXPECT_EQ(glm::length(probe.lastForce()), 0.0);
  EXPECT_EQ(h.stats().fault_episodes[size_t(IoStatus::kDisconnected)], 1u);
  ToolState t;
  ASSERT_TRUE(buf.consumeToolFromRender(t));
  EXPECT_EQ(t.safe, 1);
  EXPECT_EQ(t.fault, uint8_t(IoStatus::kDisconnected));
  // The black box froze at the start of the fault: its dump ends with the fault's
  // first tick, and every field of a record is filled.
  ASSERT_TRUE(h.blackbox().frozen());
  EXPECT_EQ(h.blackbox().reason(), FreezeReason::kDeviceFault);
  std::vector<TickRecord> dump;
  ASSERT_TRUE(h.blackbox().takeSnapshot(dump));  // ... and thaws, re-armed
  ASSERT_EQ(dump.size(), 2000u);  // every tick so far: fewer than the ring holds
  EXPECT_EQ(dump.back().tick, 1999u);
  EXPECT_EQ(dump.back().io_status, uint8_t(IoStatus::kDisconnected));
  EXPECT_EQ(dump.back().safe, 1);
  const TickRecord& before = dump[dump.size() - 2];
  EXPECT_EQ(before.io_status, uint8_t(IoStatus::kOk));
  EXPECT_GT(std::abs(before.force_scene_n[2]), 0.1f);
  EXPECT_GT(before.device_scene_mm[2], 100.0f);
  EXPECT_GT(before.tool_scene_mm[2], before.device_scene_mm[2]);  // the proxy stays on the skin
  EXPECT_EQ(before.time_ns, int64_t(1998) * 1000000);
  EXPECT_EQ(before.period_error_ns, 0);
  EXPECT_EQ(dump[1990].period_error_ns, 250000);
  h.tick(int64_t(2001) * 1000000, 1000000, 42000);  // the same fault goes on: no new dump
  EXPECT_FALSE(h.blackbox().frozen());
  for (int k = 2002; k < 2600; ++k) h.tick(int64_t(k) * 1000000, 1000000);
  EXPECT_GT(glm::length(probe.lastForce()), 0.1);  // back, force ramped in again
  EXPECT_EQ(h.stats().fault_ticks[size_t(IoStatus::kDisconnected)], 500u);
}

TEST(Haptic, DroppedReportsBecomeATimeoutAndTheSafeState) {
  Llo llo = phantomLlo();
  const TissueTable tissues;
  SceneBuffer buf;
  SimProbe probe(script(R"({"faults": {"drop_probability": 1.0}, "waypoints": [{"position_mm": [100, 100, 175]}]})"));
  probe.open();
  HapticConfig cfg = quiet();
  HapticLoop h(probe, llo, tissues, buf, cfg);
  for (int k = 0; k < cfg.no_data_timeout_ticks + 5; ++k) h.tick(int64_t(k) * 1000000, 1000000);
  EXPECT_EQ(h.stats().fault_episodes[size_t(IoStatus::kTimeout)], 1u);
  EXPECT_EQ(glm::length(probe.lastForce()), 0.0);
}

TEST(Haptic, TheHapticThreadAllocatesNothingAfterStart) {
  Llo llo = phantomLlo();
  const TissueTable tissues;
  SceneBuffer buf;
  SimProbe probe(script(kIntoSkull));
  probe.open();
  HapticLoop h(probe, llo, tissues, buf, quiet());
  h.start();
  // Until it has ticked for two simulated seconds and cut into the skull (splitting
  // leaves into bricks from the pool).
  EXPECT_TRUE(test::eventually([&] { return h.ticksLive() >= 2000 && buf.editsSent() > 50; }));
  h.stop();
  EXPECT_GE(h.stats().ticks, 2000u);
  EXPECT_GT(h.stats().edits_made, 50u);
  EXPECT_EQ(h.stats().allocations_after_start, 0u);
  // The counter works: this thread allocates.
  const uint64_t before = threadAllocations();
  auto* p = new std::vector<int>(100);
  delete p;
  EXPECT_GT(threadAllocations(), before);
}

// The console's reset, a change of tool and the live snapshots, from other threads
// while the loop runs (also under ThreadSanitizer): the LLO goes back to its start
// exactly, the render side gets the reset in the stream's order, and the haptic
// thread allocates nothing for any of it.
TEST(Haptic, AResetATakenUpToolAndLiveSnapshotsAllocateNothingAndLoseNothing) {
  Llo llo = phantomLlo();
  const Llo start = llo;
  ASSERT_TRUE(llo.sameShape(start));
  Llo copy = llo;
  const TissueTable tissues;
  SceneBuffer buf;
  SimProbe probe(script(kIntoSkull));
  probe.open();
  HapticConfig cfg = quiet();
  cfg.tools = 2;
  cfg.instruments[1] = test::instrument("drill", 3.0);  // fits the hole the first one made
  HapticLoop h(probe, llo, tissues, buf, cfg);
  SpscRing<LiveSnapshot> live(64);
  h.start({.reset_from = &start, .live = &live, .live_every_ticks = 10});
  // The render side, on this thread: replays every record on its copy, a reset included.
  RemovalCounts counts;
  MaterialField field(copy, cfg.worn_bricks);
  std::vector<LiveSnapshot> seen;
  uint64_t resets_applied = 0, big_cuts = 0;
  auto consume = [&] {
    CutRecord r;
    while (buf.consumeEditFromRender(r)) {
      if (r.kind == CutRecord::kReset) {
        copy = start;
        field.clear();
        counts = RemovalCounts{};
        ++resets_applied;
      } else {
        big_cuts += r.tool == 1;
        (void)applyCut(copy, &field, tissues, r, counts);
      }
    }
    LiveSnapshot s;
    while (live.tryPop(s)) seen.push_back(s);
  };
  EXPECT_TRUE(test::eventually([&] { consume(); return buf.editsSent() > 50; }));
  h.setTool(1);
  EXPECT_TRUE(test::eventually([&] { consume(); return big_cuts > 10; }));
  EXPECT_TRUE(h.requestReset());
  EXPECT_TRUE(test::eventually([&] { consume(); return h.resetsDone() == 1; }));
  h.setPaused(true);  // no cut after the reset from here
  EXPECT_TRUE(test::eventually([&] { consume(); return !seen.empty() && seen.back().paused; }));
  h.stop();
  consume();
  EXPECT_EQ(h.stats().allocations_after_start, 0u);
  EXPECT_EQ(resets_applied, 1u);
  EXPECT_EQ(buf.editsSent(), buf.editsConsumed());
  // Whatever was cut after the reset and before the pause, both copies hold the same.
  const Volume a = llo.decode(), b = copy.decode();
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(seen.back().resets, 1u);
  EXPECT_EQ(seen.back().tool, 1);
  // What was removed before the reset stays counted on the haptic side (harm done is not
  // undone by a reset); the consumer here started its count again at the reset record.
  EXPECT_GT(h.stats().removed.voxels_touched, counts.voxels_touched);
  EXPECT_GT(seen.size(), 10u);
}

// The haptic thread cuts continuously while the consumer stalls; afterwards every edit
// arrives in order and replaying them makes the consumer's copy identical.
void stallTest(uint64_t stall_ticks) {
  Llo llo = phantomLlo();
  Llo copy = llo;
  const TissueTable tissues;
  SceneBuffer buf;
  // An open loop presses as hard as the device allows: 3 N, under the drill's stall force.
  SimProbe probe(script(R"({"max_force_n": 3.0, "waypoints": [
      {"position_mm": [100, 100, 195]},
      {"position_mm": [100, 100, 120], "speed_mm_s": 30, "cut": true},
      {"position_mm": [140, 100, 120], "speed_mm_s": 30, "cut": true},
      {"position_mm": [140, 140, 120], "speed_mm_s": 30, "cut": true}]})"));
  probe.open();
  HapticLoop h(probe, llo, tissues, buf, quiet());
  h.start();
  // The render side does nothing for `stall_ticks` haptic ticks.
  EXPECT_TRUE(test::eventually([&] { return h.ticksLive() >= stall_ticks; }));
  h.stop();
  RemovalCounts counts;
  MaterialField field(copy, quiet().worn_bricks);
  CutRecord r;
  uint32_t expect_seq = 0;
  while (buf.consumeEditFromRender(r)) {
    ASSERT_EQ(r.sequence, expect_seq++);
    (void)applyCut(copy, &field, tissues, r, counts);
  }
  EXPECT_GT(buf.editsSent(), stall_ticks / 4);  // it cut most ticks of the stall
  EXPECT_EQ(buf.editsSent(), buf.editsConsumed());
  EXPECT_EQ(h.stats().cuts_paused_ring_full, 0u);
  const Volume a = llo.decode(), b = copy.decode();
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.labels, b.labels);
}

TEST(SceneBuffer, NoEditIsLostAcrossAShortStall) { stallTest(1500); }

// A ring of four slots that nobody empties: after four cuts the haptic thread pauses
// cutting (and counts it) rather than make an edit it cannot send; once the ring is
// emptied it cuts again, and the consumer's copy matches the haptic thread's LLO.
TEST(SceneBuffer, AFullRingPausesCuttingAndLosesNothing) {
  Llo llo = phantomLlo();
  Llo copy = llo;
  const TissueTable tissues;
  SceneBuffer buf(4);
  SimProbe probe(script(kIntoSkull));
  probe.open();
  HapticLoop h(probe, llo, tissues, buf, quiet());
  int64_t k = 0;
  while (h.stats().cuts_paused_ring_full == 0 && k < 5000) ++k, h.tick(k * 1000000, 1000000);
  ASSERT_GT(h.stats().cuts_paused_ring_full, 0u) << "the script never cut";
  EXPECT_EQ(buf.editsSent(), 4u);
  EXPECT_EQ(h.stats().edits_made, 4u);
  for (int i = 0; i < 10; ++i) ++k, h.tick(k * 1000000, 1000000);
  EXPECT_EQ(buf.editsSent(), 4u);  // still paused: no edit was made
  EXPECT_GE(h.stats().cuts_paused_ring_full, 11u);
  RemovalCounts counts;
  MaterialField field(copy, quiet().worn_bricks);
  CutRecord r;
  auto drain = [&] {
    while (buf.consumeEditFromRender(r)) (void)applyCut(copy, &field, tissues, r, counts);
  };
  drain();
  for (int i = 0; i < 3; ++i) ++k, h.tick(k * 1000000, 1000000);
  EXPECT_GT(buf.editsSent(), 4u);  // cutting again
  drain();
  EXPECT_EQ(buf.editsSent(), buf.editsConsumed());
  EXPECT_EQ(llo.decode().samples, copy.decode().samples);
}

}  // namespace
}  // namespace microsim

namespace microsim {
namespace {

// A bone slab (skull, label 2) under z = 32 mm in a 64^3 cube of 1 mm voxels.
Llo boneSlab() {
  return test::labelPhantom([](glm::dvec3 p) { return p.z < 32.0 ? uint8_t(2) : uint8_t(0); }, 90);
}

HapticConfig withTool(const InstrumentSpec& s) {
  HapticConfig c = quiet();
  c.instruments[0] = s;
  return c;
}

// The drill pressed on bone at a held force: the loop's own force, the burr's speed and
// the tissue's hardness give the removal rate of Archard's law, K F v / H.
TEST(Instruments, TheDrillRemovesBoneAtArchardsRateForTheForceItPresses) {
  const TissueTable tissues;
  for (double force : {0.5, 1.0}) {
    Llo llo = boneSlab();
    SceneBuffer buf;
    ManualProbe probe(8.0);
    const InstrumentSpec drill = test::instrument("drill", 2.0);
    HapticLoop h(probe, llo, tissues, buf, withTool(drill));
    probe.position_mm = {32, 32, 40};
    probe.buttons = kButtonCut;
    // Spin up in the air (1 s: 6.7 time constants), then press with `force` by holding the
    // device force/k below the tool as it advances.
    int64_t k = 0;
    for (; k < 1000; ++k) h.tick(k * 1000000, 1000000);
    EXPECT_EQ(h.stats().removed.material[2], 0.0);  // running in the air removes nothing
    double z_tool = 34.0, start_material = 0.0;
    for (int i = 0; i < 600; ++i, ++k) {
      probe.position_mm = {32, 32, z_tool - force / 1.5};
      SessionTick out;
      TickInput in;
      in.now_ns = k * 1000000;
      in.dt_ns = 1000000;
      in.read_status = probe.read(in.reading, in.now_ns);
      h.step(in, 0, &out);
      z_tool = out.tool_scene_mm[2];
      if (i == 99) start_material = h.stats().removed.material[2];  // after the force ramp
    }
    const double removed_mm3 = h.stats().removed.material[2] - start_material;
    const double v = 2.0 * M_PI * drill.rpm / 60.0 * drill.tip_radius_mm;
    const double expect_mm3 = drill.wear_coefficient * force * v / 300.0 * 0.5;  // 0.5 s at H = 300 N/mm^2
    std::printf("drill at %.1f N: %.3f mm^3 in 0.5 s, Archard %.3f\n", force, removed_mm3, expect_mm3);
    EXPECT_NEAR(removed_mm3, expect_mm3, 0.03 * expect_mm3);
    EXPECT_LT(z_tool, 34.0 - 0.05);  // it advanced into the bone
  }
}

// A 2 mm plate of bone over air, drilled through with the device held 2 mm under it:
// when the plate gives way the force falls no faster than the configured 20 N/s, so
// breaking through does not kick the hand.
TEST(Instruments, BreakingThroughBoneDoesNotKick) {
  const TissueTable tissues;
  Llo llo = test::labelPhantom([](glm::dvec3 p) { return p.z > 30.0 && p.z < 32.0 ? uint8_t(2) : uint8_t(0); }, 90);
  SceneBuffer buf(1 << 16);
  // The hand aims 8 mm under the plate's top: 0.5 N/mm in series with bone's 1.5 N/mm.
  SimProbe probe(script(R"({"max_force_n": 8.0, "hand": {"mass_kg": 0.2, "stiffness_n_per_mm": 0.5, "damping_n_s_per_mm": 0.005},
    "waypoints": [{"position_mm": [32, 32, 40]}, {"position_mm": [32, 32, 40], "dwell_s": 0.3, "cut": true},
                  {"position_mm": [32, 32, 26], "speed_mm_s": 20, "cut": true, "dwell_s": 20}]})"));
  probe.open();
  InstrumentSpec quiet_burr = test::instrument("drill", 2.0);
  quiet_burr.vibration_scale = 0.0;  // the contact's force alone (the vibration rides on it)
  HapticConfig cfg = withTool(quiet_burr);
  HapticLoop h(probe, llo, tissues, buf, cfg);
  double worst_drop_n_per_s = 0.0, peak = 0.0;
  glm::dvec3 last(0.0);
  int zero_ticks = 0;
  for (int64_t k = 0; k < 20000 && zero_ticks < 200; ++k) {
    h.tick(k * 1000000, 1000000);
    const double f = glm::length(probe.lastForce()), drop = (glm::length(last) - f) * 1000.0;
    if (k > 400) worst_drop_n_per_s = std::max(worst_drop_n_per_s, drop);
    peak = std::max(peak, f);
    zero_ticks = k > 1500 && f == 0.0 ? zero_ticks + 1 : 0;
    last = probe.lastForce();
    CutRecord r;
    while (buf.consumeEditFromRender(r)) {
    }
  }
  std::printf("break-through: peak %.2f N, fastest fall %.1f N/s\n", peak, worst_drop_n_per_s);
  EXPECT_EQ(zero_ticks, 200) << "the drill never got through";
  EXPECT_GT(peak, 1.5);
  EXPECT_LE(worst_drop_n_per_s, cfg.force_fall_n_per_s * 1.01);
}

// Pressed 4 mm into bone (6 N at 1.5 N/mm, over the drill's 5 N stall force) the burr
// stalls and removes nothing; eased to 1 mm it restarts and cuts.
TEST(Instruments, TheDrillStallsUnderTooMuchForce) {
  const TissueTable tissues;
  Llo llo = boneSlab();
  SceneBuffer buf(1 << 16);
  ManualProbe probe(8.0);
  HapticLoop h(probe, llo, tissues, buf, withTool(test::instrument("drill", 2.0)));
  probe.position_mm = {32, 32, 40};
  probe.buttons = kButtonCut;
  int64_t k = 0;
  for (; k < 1000; ++k) h.tick(k * 1000000, 1000000);  // spun up in the air
  probe.position_mm.z = 30.0;
  for (; k < 2000; ++k) h.tick(k * 1000000, 1000000);
  const double pushed = h.stats().removed.material[2];
  for (; k < 3000; ++k) h.tick(k * 1000000, 1000000);
  EXPECT_GT(glm::length(probe.commanded_n), 5.0);
  EXPECT_EQ(h.stats().removed.material[2], pushed);  // stalled: nothing more
  probe.position_mm.z = 33.0;
  for (; k < 4000; ++k) h.tick(k * 1000000, 1000000);
  EXPECT_GT(h.stats().removed.material[2], pushed + 0.5);
}

// The aspirator sucking brain (each tick's removal would let a yielding contact's force
// ease off at force_fall_n_per_s), then the hand drawn out of the brain into free air in
// one tick: the force is zero at once. Easing it from the contact left behind pushed
// the hand in free air (the craniotomy felt up to 4 N for 0.1 s with no tissue near).
// Drawn out slowly, the force follows the brain's spring, k times what is left of the
// press (0.12 N/mm, config/tissues.json), never more.
TEST(Instruments, AToolDrawnOutOfTissueFeelsNothingInFreeAir) {
  const TissueTable tissues;
  const double k_brain = tissues[kLabelBrain].stiffness_n_per_mm;
  for (const bool fast : {true, false}) {
    Llo llo = test::labelPhantom([](glm::dvec3 p) { return p.z < 32.0 ? uint8_t(kLabelBrain) : uint8_t(0); }, 90);
    SceneBuffer buf(1 << 16);
    ManualProbe probe(8.0);
    HapticLoop h(probe, llo, tissues, buf, withTool(test::instrument("aspirator", 1.5)));
    probe.position_mm = {32, 32, 40};
    int64_t k = 0;
    for (; k < 100; ++k) h.tick(k * 1000000, 1000000);
    probe.buttons = kButtonCut;
    probe.position_mm.z = 29.0;  // 4.5 mm into the brain's surface at the tip (r 1.5): 0.54 N, under its 1 N yield
    for (; k < 200; ++k) {
      h.tick(k * 1000000, 1000000);
      CutRecord r;
      while (buf.consumeEditFromRender(r)) {
      }
    }
    ASSERT_GT(h.stats().edits_made, 10u) << "the aspirator took nothing";
    const double pressed = glm::length(probe.commanded_n);
    ASSERT_GT(pressed, 0.1);
    if (fast) {
      probe.position_mm.z = 40.0;
      h.tick(k * 1000000, 1000000);
      EXPECT_EQ(glm::length(probe.commanded_n), 0.0) << "a force in free air";
      continue;
    }
    // 0.1 mm a tick: from wherever the brain's surface is now (the tip sank as it sucked).
    double worst_excess = -1.0;
    for (int i = 0; i < 100; ++i, ++k) {
      probe.position_mm.z += 0.1;
      h.tick(k * 1000000, 1000000);
      ToolState t;
      ASSERT_TRUE(buf.consumeToolFromRender(t));
      const double f = glm::length(probe.commanded_n), press = std::max(0.0, t.tool_scene_mm[2] - probe.position_mm.z);
      worst_excess = std::max(worst_excess, f - k_brain * press);
    }
    EXPECT_LE(worst_excess, 0.01);
    EXPECT_EQ(glm::length(probe.commanded_n), 0.0);  // 10 mm up: in the air
  }
}

// The bipolar's grasp: with the pedal held on brain the tines hold it, and lifting the
// tool stretches the tissue at brain's stiffness (0.12 N/mm, config/tissues.json) until
// the pull reaches the forceps' slip force (0.5 N, config/instruments.json), where it
// stays as the tissue slides between the tines. Without the pedal, or on bone, lifting
// is free; letting go eases the pull off at the give-way rate, not in one tick.
TEST(Instruments, TheBipolarGraspsSoftTissueAndItSlipsAtItsLimit) {
  const TissueTable tissues;
  const double k_brain = tissues[kLabelBrain].stiffness_n_per_mm;
  const InstrumentSpec bipolar = test::instrument("bipolar", 1.0);
  ASSERT_GT(bipolar.grasp_slip_n, 0.0);
  for (const uint8_t label : {uint8_t(kLabelBrain), uint8_t(kLabelSkull)}) {
    for (const uint32_t pedal : {0u, uint32_t(kButtonCut)}) {
      Llo llo = test::labelPhantom([&](glm::dvec3 p) { return p.z < 32.0 ? label : uint8_t(0); }, 90);
      SceneBuffer buf(1 << 16);
      ManualProbe probe(8.0);
      HapticConfig cfg = withTool(bipolar);
      HapticLoop h(probe, llo, tissues, buf, cfg);
      probe.position_mm = {32, 32, 40};
      int64_t k = 0;
      const auto run = [&](int ticks) {
        for (int i = 0; i < ticks; ++i, ++k) h.tick(k * 1000000, 1000000);
      };
      run(200);
      probe.position_mm.z = 32.9;  // the tip (1 mm) resting 0.1 mm into the surface
      run(300);
      probe.buttons = pedal;       // close the tines
      run(50);
      const bool grasps = pedal != 0 && label == kLabelBrain;
      for (const double lift : {1.0, 2.0, 3.0}) {  // above the resting height
        probe.position_mm.z = 33.0 + lift;
        run(50);
        const double expect = grasps ? k_brain * lift : 0.0;
        EXPECT_NEAR(-probe.commanded_n.z, expect, 0.01 + 0.03 * expect) << int(label) << " pedal " << pedal << " lift " << lift;
      }
      probe.position_mm.z = 33.0 + 8.0;  // 0.96 N of stretch: it slips at 0.5 N
      run(50);
      EXPECT_NEAR(-probe.commanded_n.z, grasps ? bipolar.grasp_slip_n : 0.0, 0.01);
      probe.position_mm.z = 33.0 + 10.0;  // slid between the tines: the pull stays at the slip force
      run(50);
      EXPECT_NEAR(-probe.commanded_n.z, grasps ? bipolar.grasp_slip_n : 0.0, 0.01);
      if (!grasps) continue;
      probe.buttons = 0;  // let go
      h.tick(k * 1000000, 1000000), ++k;
      const double after_one = -probe.commanded_n.z;
      EXPECT_NEAR(after_one, bipolar.grasp_slip_n - cfg.force_fall_n_per_s * 1e-3, 1e-6);  // eased, not dropped
      run(100);
      EXPECT_EQ(glm::length(probe.commanded_n), 0.0);
    }
  }
}

// Cutting into bone stored as one uniform node, with no spare bricks to split it into:
// every cut record is refused by the pools, and each is counted as an edit lost (on the
// console too, through editsLostLive()), not silently dropped.
TEST(Instruments, ACutThePoolsCannotHoldIsCountedLost) {
  const TissueTable tissues;
  Volume v;
  v.dims = glm::ivec3(64);
  v.samples.assign(v.voxelCount(), 0);
  v.labels.assign(v.voxelCount(), 0);
  for (int z = 0; z < 32; ++z)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        v.samples[v.index(x, y, z)] = 90;
        v.labels[v.index(x, y, z)] = kLabelSkull;
      }
  Llo llo = encodeLlo(v, {8, 0.0, 0}, nullptr, 0, 0);  // no spare nodes or bricks
  SceneBuffer buf(1 << 16);
  ManualProbe probe(8.0);
  InstrumentSpec laser;
  laser.law = InstrumentLaw::kAblate;
  laser.tip_radius_mm = 3.0;
  laser.shaft_radius_mm = 0.0;
  HapticLoop h(probe, llo, tissues, buf, withTool(laser));
  probe.position_mm = {32, 32, 40};
  int64_t k = 0;
  for (; k < 200; ++k) h.tick(k * 1000000, 1000000);
  probe.position_mm.z = 33.0;  // 2 mm into the bone
  probe.buttons = kButtonCut;
  for (; k < 400; ++k) h.tick(k * 1000000, 1000000);
  EXPECT_TRUE(h.stats().pool_full);
  EXPECT_GT(h.stats().edits_pool_full, 0u);
  EXPECT_EQ(h.editsLostLive(), h.stats().edits_pool_full);
}

// A device that renders no force (a mouse) is measured by the force the contact computed.
TEST(Instruments, ADeviceWithoutForceStillGetsForceMetrics) {
  const TissueTable tissues;
  Llo llo = boneSlab();
  const LabelCounts initial = countLabels(llo);
  SceneBuffer buf(1 << 16);
  ManualProbe probe(0.0);  // no force output
  HapticLoop h(probe, llo, tissues, buf, withTool(test::instrument("probe", 2.0)));
  MetricsAccumulator metrics(tissues, initial, 1.0, ScoringConfig{});
  h.connect({.metrics = &metrics});
  probe.position_mm = {32, 32, 40};
  for (int64_t k = 0; k < 1000; ++k) {
    if (k >= 300) probe.position_mm.z = 33.0;  // 1 mm into bone
    h.tick(k * 1000000, 1000000);
  }
  EXPECT_EQ(glm::length(probe.commanded_n), 0.0);  // nothing rendered
  EXPECT_NEAR(metrics.total().max_force_n, 1.5, 0.05);  // k x 1 mm, computed
}

// One tick's outcome, seen by each consumer in its own frame: the recording keeps the
// report as the device gave it, the black box, the views and the console the scene's
// (here scene = 2 x device + (5, 0, 0) mm, worked by hand). The sinks are given once,
// before the first tick.
TEST(Haptic, EachConsumerSeesTheSameTickInTheFrameItsFieldNames) {
  const TissueTable tissues;
  Llo llo = boneSlab();
  SceneBuffer buf(1 << 16);
  ManualProbe probe(8.0);
  HapticConfig cfg = withTool(test::instrument("probe", 2.0));
  cfg.device_scale = 2.0;
  cfg.device_offset_mm = {5.0, 0.0, 0.0};
  HapticLoop h(probe, llo, tissues, buf, cfg);
  SessionTickRing ring(8);
  SpscRing<LiveSnapshot> live(8);
  h.connect({.session_start_ns = 1'000'000, .record = &ring, .live = &live, .live_every_ticks = 1});
  probe.position_mm = {10.0, 16.0, 30.0};  // the scene's (25, 32, 60): above the slab
  h.tick(3'000'000, 1'000'000);
  SessionTick rec;
  ASSERT_TRUE(ring.tryPop(rec));
  EXPECT_EQ(rec.time_ns, 2'000'000);  // from the session's start
  EXPECT_DOUBLE_EQ(rec.reading_device_mm[0], 10.0);
  EXPECT_DOUBLE_EQ(rec.reading_device_mm[2], 30.0);
  EXPECT_DOUBLE_EQ(rec.tool_scene_mm[0], 25.0);
  EXPECT_DOUBLE_EQ(rec.tool_scene_mm[2], 60.0);
  ToolState ts;
  ASSERT_TRUE(buf.consumeToolFromRender(ts));
  EXPECT_DOUBLE_EQ(ts.device_scene_mm[0], 25.0);
  EXPECT_DOUBLE_EQ(ts.device_scene_mm[1], 32.0);
  EXPECT_DOUBLE_EQ(ts.tool_scene_mm[2], 60.0);
  LiveSnapshot snap;
  ASSERT_TRUE(live.tryPop(snap));
  EXPECT_DOUBLE_EQ(snap.tool_scene_mm[0], 25.0);
  EXPECT_DOUBLE_EQ(snap.time_s, 0.002);
  h.blackbox().requestDump();
  h.tick(4'000'000, 1'000'000);
  std::vector<TickRecord> dump;
  ASSERT_TRUE(h.blackbox().takeSnapshot(dump));
  ASSERT_EQ(dump.size(), 2u);
  EXPECT_FLOAT_EQ(dump[0].device_scene_mm[0], 25.0f);
  EXPECT_EQ(dump[0].time_ns, 3'000'000);  // the black box keeps the monotonic clock
  // Configure, then activate: no sink changes once a tick has run.
  EXPECT_THROW(h.connect({}), std::logic_error);
}

// The drill switched off, a probe and a bipolar pressed on bone, and the drill running
// in free air: nothing is removed.
TEST(Instruments, NothingIsRemovedWithoutContactOrWithTheDrillOffOrByAProbe) {
  const TissueTable tissues;
  for (const char* name : {"drill", "probe", "bipolar"}) {
    for (uint32_t buttons : {0u, uint32_t(kButtonCut)}) {
      if (std::string(name) == "drill" && buttons) continue;  // the drill on is the test above
      Llo llo = boneSlab();
      SceneBuffer buf;
      ManualProbe probe(8.0);
      HapticLoop h(probe, llo, tissues, buf, withTool(test::instrument(name, 2.0)));
      probe.position_mm = {32, 32, 40};
      probe.buttons = buttons;
      for (int64_t k = 0; k < 2000; ++k) {
        if (k >= 500) probe.position_mm.z = 33.0;  // pressing 1 mm in
        h.tick(k * 1000000, 1000000);
      }
      EXPECT_EQ(h.stats().removed.voxels_touched, 0u) << name << " buttons " << buttons;
      EXPECT_EQ(buf.editsSent(), 0u) << name;
      EXPECT_GT(glm::length(probe.commanded_n), 1.0) << name;  // it was pressed on the bone
    }
  }
}

// The simulated hand (0.2 kg, 0.5 N/mm, 5 N s/m) pushes a 4 mm cutting burr 3 mm into
// bone: the loop is closed through the force it renders. The drill advances as it
// removes, the force settles near the grip's 1.5 N without sustained oscillation, and
// the passivity observer's energy stays within a small bound.
TEST(Instruments, UnderTheHandDrillingBoneIsStable) {
  const TissueTable tissues;
  Llo llo = boneSlab();
  SceneBuffer buf(1 << 16);
  SimProbe probe(script(R"({"max_force_n": 8.0, "hand": {"mass_kg": 0.2, "stiffness_n_per_mm": 0.5, "damping_n_s_per_mm": 0.005},
    "waypoints": [{"position_mm": [32, 32, 40]}, {"position_mm": [32, 32, 40], "dwell_s": 0.5, "cut": true},
                  {"position_mm": [32, 32, 31], "speed_mm_s": 20, "cut": true, "dwell_s": 3}]})"));
  probe.open();
  HapticLoop h(probe, llo, tissues, buf, withTool(test::instrument("drill", 2.0)));
  std::vector<double> f, z;
  for (int64_t k = 0; k < 4000; ++k) {
    SessionTick out;
    TickInput in;
    in.now_ns = k * 1000000;
    in.dt_ns = 1000000;
    in.read_status = probe.read(in.reading, in.now_ns);
    in.edit_room = true;
    h.step(in, 0, &out);
    f.push_back(glm::length(glm::dvec3(out.force_scene_n[0], out.force_scene_n[1], out.force_scene_n[2])));
    z.push_back(out.reading_device_mm[2]);
    CutRecord r;
    while (buf.consumeEditFromRender(r)) {
    }
  }
  // The last 2 s: the force's spread about its mean, after removing a straight trend in z.
  double mean = 0.0;
  for (size_t i = 2000; i < 4000; ++i) mean += f[i] / 2000.0;
  double var = 0.0;
  for (size_t i = 2000; i < 4000; ++i) var += (f[i] - mean) * (f[i] - mean) / 2000.0;
  const double advance = z[2000] - z[3999];
  std::printf("hand on bone: force %.3f N +- %.3f N (vibration included), advanced %.2f mm in 2 s, passivity %.4f J\n",
              mean, std::sqrt(var), advance, h.stats().passivity_min_j);
  // The grip (0.5 N/mm) and bone (1.5 N/mm) in series over the 3 mm press: 1.125 N at
  // first, less as the drill advances towards the scripted point.
  EXPECT_GT(mean, 0.3);
  EXPECT_LT(mean, 1.2);
  // The vibration alone is 0.4 N x sin: sd 0.28 N; an unstable contact grows past the clamp.
  EXPECT_LT(std::sqrt(var), 0.4);
  EXPECT_GT(advance, 0.1);  // the drill advances as it removes
  EXPECT_GT(h.stats().removed.material[2], 1.0);
  EXPECT_GT(h.stats().passivity_min_j, -0.01);
}

}  // namespace
}  // namespace microsim
