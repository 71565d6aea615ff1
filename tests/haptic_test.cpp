#include <gtest/gtest.h>

#include <thread>

#include "devices/sim_probe.h"
#include "rt/alloc_count.h"
#include "rt/haptic_loop.h"
#include "scene/contact.h"
#include "scene/llo_encode.h"
#include "scene/phantom.h"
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
  c.tool_radius_mm = 4.0;     // more than a voxel of this coarse phantom
  return c;
}

TEST(Contact, ProxyStaysOutsideSolidTissueAndPushesBack) {
  const Llo llo = phantomLlo();
  const TissueTable tissues;
  ProxyContact c(llo, tissues, ContactParams{10.0, 3.0, 48});
  c.reset({100, 100, 240});
  ContactResult r;
  for (int i = 0; i < 200; ++i) r = c.update({100, 100, 170}, {0, 0, 0});  // device 20 mm into the head
  EXPECT_TRUE(r.in_contact);
  EXPECT_FALSE(c.solid(r.proxy_mm));
  EXPECT_GT(r.proxy_mm.z, 180.0);  // held at the skin
  EXPECT_GT(r.force_n.z, 0.0);     // pushing the device back out
  EXPECT_LE(glm::length(r.force_n), 10.0 + 1e-9);
  // In free air there is no force.
  for (int i = 0; i < 200; ++i) r = c.update({100, 100, 230}, {0, 0, 0});
  EXPECT_NEAR(glm::length(r.force_n), 0.0, 1e-9);
}

TEST(Haptic, ForceIsClampedToTheDeviceLimit) {
  Llo llo = phantomLlo();
  const TissueTable tissues;
  SceneBuffer buf;
  SimProbe probe(script(kIntoSkull));
  probe.open();
  HapticLoop h(probe, llo, tissues, buf, quiet());
  h.setCutEnabled(false);
  double max_force = 0.0;
  for (int k = 0; k < 3000; ++k) {
    h.tick(int64_t(k) * 1000000, 1000000);
    max_force = std::max(max_force, glm::length(probe.lastForce()));
  }
  EXPECT_GT(max_force, 1.9);   // deep in the skull the spring saturates...
  EXPECT_LE(max_force, 2.0);   // ...at the script's 2 N limit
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
  EXPECT_GT(std::abs(before.force_n[2]), 0.1f);
  EXPECT_GT(before.device_mm[2], 100.0f);
  EXPECT_GT(before.proxy_mm[2], before.device_mm[2]);  // the proxy stays on the skin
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

// The haptic thread cuts continuously while the consumer stalls; afterwards every edit
// arrives in order and replaying them makes the consumer's copy identical.
void stallTest(uint64_t stall_ticks) {
  Llo llo = phantomLlo();
  Llo copy = llo;
  const TissueTable tissues;
  SceneBuffer buf;
  SimProbe probe(script(R"({"waypoints": [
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
  CutRecord r;
  uint32_t expect_seq = 0;
  while (buf.consumeEditFromRender(r)) {
    ASSERT_EQ(r.sequence, expect_seq++);
    (void)carveSphere(copy, tissues, r, counts);
  }
  EXPECT_GT(buf.editsSent(), stall_ticks / 4);  // it cut most ticks of the stall
  EXPECT_EQ(buf.editsSent(), buf.editsConsumed());
  EXPECT_EQ(h.stats().cuts_paused_ring_full, 0u);
  const Volume a = llo.decode(), b = copy.decode();
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.labels, b.labels);
}

TEST(SceneBuffer, NoEditIsLostAcrossAShortStall) { stallTest(1500); }

}  // namespace
}  // namespace microsim
