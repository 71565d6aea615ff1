// Runs under umockdev-wrapper (see tests/CMakeLists.txt): the real libusb transport
// (devices/usb_link.h) and the USB probe backend against a device emulated by a
// umockdev testbed: tests/umockdev/usb_probe.umockdev describes it (sysfs
// attributes and descriptors), and usb_probe.ioctl replays its interrupt IN
// transfers as USBDEVFS_REAPURBNDELAY records, ending with the URB failing ENODEV
// (the cable pulled). Regenerate both with tests/umockdev/make_usb_probe.py.
#include <gtest/gtest.h>
#include <umockdev.h>

#include <chrono>
#include <thread>

#include "devices/usb_link.h"
#include "devices/usb_probe.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

const std::string kDir = std::string(MICROSIM_SOURCE_DIR) + "/tests/umockdev/";
const char* kSysfs = "/sys/devices/pci0000:00/0000:00:14.0/usb1/1-4";

// A passive probe (no force output): the ioctl replay serves one URB at a time.
UsbProbeConfig passiveConfig() {
  return UsbProbeConfig::parse(R"({"backend": "usb", "name": "emulated USB probe", "vendor_id": "0x1209",
      "product_id": "0x4d54", "force_output": false, "in_flight": 1, "timeout_ms": 1000})",
                               "test.json", ".");
}

class Testbed {
 public:
  Testbed() : tb_(umockdev_testbed_new()) { add("usb_probe.umockdev", "/dev/bus/usb/001/011", "usb_probe.ioctl"); }
  ~Testbed() { g_object_unref(tb_); }
  void add(const std::string& dev, const char* node, const std::string& ioctl) {
    GError* e = nullptr;
    if (!umockdev_testbed_add_from_file(tb_, (kDir + dev).c_str(), &e) ||
        !umockdev_testbed_load_ioctl(tb_, node, (kDir + ioctl).c_str(), &e)) {
      ADD_FAILURE() << "umockdev testbed: " << (e ? e->message : "?");
      if (e) g_error_free(e);
    }
  }
  void remove() { umockdev_testbed_remove_device(tb_, kSysfs); }

 private:
  UMockdevTestbed* tb_;
};

// Polls the probe as the haptic loop does until it reports a disconnect (or 5 s): the
// last status and how many reads gave a state before it.
struct Polled {
  IoStatus last = IoStatus::kNoData;
  int ok_reads = 0;
};
Polled pollUntilDisconnected(UsbProbe& p) {
  ProbeState s;
  Polled r;
  (void)test::eventually(
      [&] {
        r.last = p.read(s, monotonicNs());
        if (r.last == IoStatus::kOk) ++r.ok_reads;
        return r.last == IoStatus::kDisconnected;
      },
      std::chrono::seconds(5));
  return r;
}

TEST(UsbUmockdev, LibusbListsTheEmulatedDevice) {
  Testbed tb;
  bool found = false;
  for (const UsbDeviceInfo& d : listUsbDevices())
    if (d.vendor_id == 0x1209 && d.product_id == 0x4d54) {
      found = true;
      EXPECT_EQ(d.bus, 1);
      EXPECT_EQ(d.address, 11);
    }
  EXPECT_TRUE(found) << "libusb did not list the umockdev device";
}

TEST(UsbUmockdev, ReadsReplayedStatesRejectsBadOnesAndReportsTheUnplug) {
  Testbed tb;
  UsbProbe p(passiveConfig());
  ASSERT_NO_THROW(p.open());
  const Polled polled = pollUntilDisconnected(p);
  EXPECT_EQ(polled.last, IoStatus::kDisconnected);
  EXPECT_GT(polled.ok_reads, 0) << "no state read before the unplug";
  EXPECT_EQ(p.packets(), 10u);   // every valid record decoded
  EXPECT_EQ(p.rejected(), 2u);   // the bad CRC and the repeated sequence number
  EXPECT_EQ(p.lostPackets(), 0u);
  const auto last = p.lastPositionUm();
  EXPECT_EQ(last[0], 9000);
  EXPECT_EQ(last[1], 20000);
  EXPECT_EQ(last[2], 85500);
}

TEST(UsbUmockdev, ReconnectsWhenTheDeviceComesBack) {
  Testbed tb;
  UsbProbe p(passiveConfig());
  ASSERT_NO_THROW(p.open());
  ASSERT_EQ(pollUntilDisconnected(p).last, IoStatus::kDisconnected);
  tb.remove();
  tb.add("usb_probe_replug.umockdev", "/dev/bus/usb/001/012", "usb_probe_replug.ioctl");
  EXPECT_TRUE(test::eventually([&] { return p.packets() >= 20u; }, std::chrono::seconds(5)));
  EXPECT_GE(p.reconnects(), 1u);
  EXPECT_EQ(p.packets(), 20u);
}

TEST(UsbUmockdev, OpenNamesTheMissingDevice) {
  UsbProbeConfig c = passiveConfig();
  c.product_id = 0x0001;
  UsbProbe p(c);
  try {
    p.open();
    FAIL() << "opened a device that is not there";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("1209:0001"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace microsim
