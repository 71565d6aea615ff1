// Runs under umockdev-wrapper (see tests/CMakeLists.txt) with a umockdev testbed
// built here: a hidraw device described in tests/umockdev/force_probe.umockdev, its
// HIDIOCGRDESCSIZE answered from the .ioctl file and its reports scripted in the
// .script file. The real hidapi backend lists it, opens it and reads the reports;
// removing the device from the testbed is the cable being pulled.
#include <gtest/gtest.h>
#include <umockdev.h>

#include <thread>

#include "devices/hid_probe.h"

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
  bool saw_cut = false, saw_malformed = false, disconnected = false;
  glm::dvec3 last(0.0);
  for (int tick = 0; tick < 3000 && !disconnected; ++tick) {
    const IoStatus st = probe.read(s, int64_t(tick) * 1000000);
    if (st == IoStatus::kOk) {
      last = s.position_mm;
      saw_cut |= (s.buttons & kButtonCut) != 0;
    }
    saw_malformed |= st == IoStatus::kMalformed;
    disconnected = st == IoStatus::kDisconnected;
    if (tick == 1500) tb.unplug();
    (void)probe.write(ProbeCommand{{0.5, 0.0, -0.25}});
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(probe.reportsRead(), 4u);
  EXPECT_EQ(probe.malformed(), 1u);
  EXPECT_TRUE(saw_malformed);
  EXPECT_TRUE(saw_cut);
  EXPECT_NEAR(last.x, 101.0, 1e-9);  // µm -> mm
  EXPECT_NEAR(last.z, 147.0, 1e-9);
  EXPECT_TRUE(disconnected) << "unplugging should read as a disconnect";
  // Plugged back in: the probe reconnects by itself and reads again.
  tb.plugBackIn();
  bool back = false;
  for (int tick = 0; tick < 3000 && !back; ++tick) {
    back = probe.read(s, int64_t(5000 + tick) * 1000000) == IoStatus::kOk && probe.reportsRead() > 4;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_TRUE(back);
  EXPECT_EQ(probe.reconnects(), 1u);
}

}  // namespace
}  // namespace microsim
