// Runs under umockdev-wrapper (see tests/CMakeLists.txt) with a umockdev testbed
// built here: a hidraw device described in tests/umockdev/force_probe.umockdev, its
// HIDIOCGRDESCSIZE answered from the .ioctl file and its reports scripted in the
// .script file. The real hidapi backend lists it, opens it and reads the reports;
// removing the device from the testbed is the cable being pulled.
#include <gtest/gtest.h>
#include <umockdev.h>

#include <thread>

#include "devices/hid_probe.h"
#include "devices/clock.h"
#include "rt/haptic_loop.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

const std::string kConfig = std::string(MICROSIM_SOURCE_DIR) + "/config/devices/generic_force_probe.json";
const std::string kDir = std::string(MICROSIM_SOURCE_DIR) + "/tests/umockdev/";
const char* kSysfs = "/sys/devices/pci0000:00/0000:00:14.0/usb1/1-2/1-2:1.0/0003:1209:4D53.0007/hidraw/hidraw0";

class Testbed {
 public:
  Testbed() : tb_(umockdev_testbed_new()) {
    GError* e = nullptr;
    if (!umockdev_testbed_add_from_file(tb_, (kDir + "force_probe.umockdev").c_str(), &e) ||
        !umockdev_testbed_load_ioctl(tb_, "/dev/hidraw0", (kDir + "force_probe.ioctl").c_str(), &e) ||
        !umockdev_testbed_load_script(tb_, "/dev/hidraw0", (kDir + "force_probe.script").c_str(), &e)) {
      ADD_FAILURE() << "umockdev testbed: " << (e ? e->message : "?");
      if (e) g_error_free(e);
    }
  }
  ~Testbed() { g_object_unref(tb_); }
  void unplug() { umockdev_testbed_remove_device(tb_, kSysfs); }
  void plugBackIn() {
    // It comes back as the next hidraw node, as the kernel numbers it.
    GError* e = nullptr;
    if (!umockdev_testbed_add_from_file(tb_, (kDir + "force_probe_replug.umockdev").c_str(), &e) ||
        !umockdev_testbed_load_ioctl(tb_, "/dev/hidraw1", (kDir + "force_probe_replug.ioctl").c_str(), &e) ||
        !umockdev_testbed_load_script(tb_, "/dev/hidraw1", (kDir + "force_probe.script").c_str(), &e))
      ADD_FAILURE() << "umockdev testbed: " << (e ? e->message : "?");
  }

 private:
  UMockdevTestbed* tb_;
};

TEST(HidUmockdev, ListsTheEmulatedDevice) {
  Testbed tb;
  bool found = false;
  for (const HidDeviceInfo& d : listHidDevices()) {
    if (d.vendor_id != 0x1209 || d.product_id != 0x4d53) continue;
    found = true;
    EXPECT_EQ(d.path, "/dev/hidraw0");
    EXPECT_EQ(d.usage_page, 0xff00);
    EXPECT_TRUE(HidMap::load(kConfig).matches(d.vendor_id, d.product_id, d.usage_page, d.usage));
  }
  EXPECT_TRUE(found) << "hidapi did not list the umockdev device";
}

TEST(HidUmockdev, ReadsScriptedReportsThenReportsTheDisconnect) {
  Testbed tb;
  HidProbe probe(HidMap::load(kConfig));
  probe.open();
  EXPECT_EQ(probe.path(), "/dev/hidraw0");
  ProbeState s;
  bool saw_cut = false, saw_malformed = false;
  glm::dvec3 last(0.0);
  int64_t tick = 0;
  // Reads as the haptic loop would, each read at a 1 ms tick's time stamp.
  const auto readOnce = [&] {
    const IoStatus st = probe.read(s, ++tick * 1000000);
    if (st == IoStatus::kOk) {
      last = s.position_mm;
      saw_cut |= (s.buttons & kButtonCut) != 0;
    }
    saw_malformed |= st == IoStatus::kMalformed;
    (void)probe.write(ProbeCommand{{0.5, 0.0, -0.25}});
    return st;
  };
  // The script's four reports and its malformed fifth, then the unplug.
  ASSERT_TRUE(test::eventually([&] {
    (void)readOnce();
    return probe.reportsRead() == 4u && probe.malformed() == 1u;
  })) << probe.reportsRead() << " reports read";
  tb.unplug();
  EXPECT_TRUE(test::eventually([&] { return readOnce() == IoStatus::kDisconnected; }))
      << "unplugging should read as a disconnect";
  EXPECT_EQ(probe.reportsRead(), 4u);
  EXPECT_EQ(probe.malformed(), 1u);
  EXPECT_TRUE(saw_malformed);
  EXPECT_TRUE(saw_cut);
  EXPECT_NEAR(last.x, 101.0, 1e-9);  // µm -> mm
  EXPECT_NEAR(last.z, 147.0, 1e-9);
  // Plugged back in: the probe reconnects by itself and reads again (the four reports,
  // and the malformed fifth, which may come within the same read, so that it says
  // kMalformed).
  tb.plugBackIn();
  EXPECT_TRUE(test::eventually([&] { return readOnce() != IoStatus::kDisconnected && probe.reportsRead() > 4; }));
  EXPECT_EQ(probe.reconnects(), 1u);
}

// The emulated probe streams its four scripted reports 20 ms apart (and a malformed
// fifth), then falls silent, still plugged in. With the config's 50 ms timeout, that
// silence is a timeout fault: never sooner than 50 ms after the last valid report came, and the probe says so until reports
// come again; a HapticLoop over it puts the probe in its safe state and counts the fault.
TEST(HidUmockdev, ADeviceThatStopsReportingIsATimeoutAndTheLoopGoesSafe) {
  Testbed tb;
  const HidMap map = HidMap::load(kConfig);
  ASSERT_EQ(map.timeout_ms, 50.0);
  HidProbe probe(map);
  probe.open();
  ProbeState s;
  int64_t last_report_ns = 0, timeout_ns = 0;
  uint64_t seen = 0;
  const int64_t start = monotonicNs();
  while (timeout_ns == 0 && monotonicNs() - start < 5'000'000'000) {
    const IoStatus st = probe.read(s, monotonicNs());
    if (probe.reportsRead() != seen) {
      seen = probe.reportsRead();
      last_report_ns = monotonicNs();
    }
    if (st == IoStatus::kTimeout && seen == 4 && probe.malformed() == 1) timeout_ns = monotonicNs();
    EXPECT_TRUE(st != IoStatus::kTimeout || seen == 4) << "a timeout between reports 20 ms apart";
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ASSERT_EQ(probe.reportsRead(), 4u);
  ASSERT_NE(timeout_ns, 0) << "the silence was never a timeout";
  EXPECT_GE(timeout_ns - last_report_ns, 49'000'000);  // not before the timeout (less a read's lag)
  EXPECT_EQ(probe.read(s, monotonicNs()), IoStatus::kTimeout);  // and it stays one
}

TEST(HidUmockdev, TheLoopOverASilentDeviceGoesSafeAsATimeout) {
  Testbed tb;
  HidProbe probe(HidMap::load(kConfig));
  probe.open();
  Llo llo = test::labelPhantom([](glm::dvec3) { return uint8_t(0); }, 0);
  const TissueTable tissues;
  SceneBuffer buf(1 << 12);
  HapticConfig cfg;
  cfg.realtime.enable = false;
  HapticLoop h(probe, llo, tissues, buf, cfg);
  const int64_t start = monotonicNs();
  int64_t k = 0;
  while (h.stats().fault_ticks[size_t(IoStatus::kTimeout)] == 0 && monotonicNs() - start < 5'000'000'000) {
    h.tick(monotonicNs(), 1000000);
    ++k;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  std::string eps;
  for (size_t i = 0; i < kIoStatusCount; ++i) eps += std::to_string(h.stats().fault_episodes[i]) + " ";
  // (The script's fifth report is malformed: that fault may come first, and the silence
  // after it then keeps the probe safe as a timeout.)
  EXPECT_GT(h.stats().fault_ticks[size_t(IoStatus::kTimeout)], 0u) << "after " << k << " ticks; episodes " << eps;
  EXPECT_EQ(probe.reportsRead(), 4u);
  h.tick(monotonicNs(), 1000000);
  ToolState ts;
  ASSERT_TRUE(buf.consumeToolFromRender(ts));
  EXPECT_TRUE(ts.safe);  // zero force
  EXPECT_EQ(ts.force_scene_n[0] * ts.force_scene_n[0] + ts.force_scene_n[1] * ts.force_scene_n[1] + ts.force_scene_n[2] * ts.force_scene_n[2], 0.0);
}

}  // namespace
}  // namespace microsim
