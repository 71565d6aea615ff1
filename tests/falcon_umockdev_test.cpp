// The Falcon backend over the real libusb transport (UsbLink), against a Falcon
// emulated behind a umockdev testbed. A usbdevfs ioctl handler stands in for the
// kernel: it takes each URB libusb submits (control requests to the FTDI chip, bulk
// OUT frames, bulk IN reads kept pending until the device has bytes), hands its
// bytes to the shipped FalconEmulator's device logic, and returns completed URBs to
// REAPURBNDELAY and DISCARDURB as the kernel would. This covers what the replayed
// ioctl records cannot: control transfers, and IN and OUT transfers in flight
// together.
#include <gtest/gtest.h>
#include <sys/ioctl.h>
#include <linux/usbdevice_fs.h>
#include <umockdev.h>

#include <cerrno>
#include <chrono>
#include <cstddef>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

#include "devices/falcon_emulator.h"
#include "devices/falcon_probe.h"
#include "test_support.h"

namespace microsim {
namespace {

using namespace std::chrono_literals;

struct Urb {
  UMockdevIoctlData* data = nullptr;  // the usbdevfs_urb, resolved (holds a reference)
};

// The kernel's side of usbdevfs for one emulated device.
class UsbfsBridge {
 public:
  explicit UsbfsBridge(FalconEmulator& dev) : dev_(dev) {
    std::string why;
    dev_.open(why);  // the device's own side is always "open"
  }
  ~UsbfsBridge() {
    for (Urb& u : pending_) umockdev_ioctl_data_unref(u.data);
    for (Urb& u : done_) umockdev_ioctl_data_unref(u.data);
  }
  uint64_t controlRequests() const { return control_; }
  uint64_t maxInFlight() const { return max_in_flight_; }

  static gboolean handle(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer self) {
    return static_cast<UsbfsBridge*>(self)->onIoctl(client);
  }

 private:
  gboolean onIoctl(UMockdevIoctlClient* client) {
    std::lock_guard l(m_);
    const gulong request = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
    switch (request) {
      case USBDEVFS_GET_CAPABILITIES: {
        UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(guint32), nullptr);
        *reinterpret_cast<guint32*>(d->data) = USBDEVFS_CAP_BULK_CONTINUATION | USBDEVFS_CAP_NO_PACKET_SIZE_LIM;
        umockdev_ioctl_data_unref(d);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      }
      case USBDEVFS_CLAIMINTERFACE:
      case USBDEVFS_RELEASEINTERFACE:
      case USBDEVFS_CLEAR_HALT:
      case USBDEVFS_RESET:
      case USBDEVFS_RESETEP: umockdev_ioctl_client_complete(client, 0, 0); return TRUE;
      case USBDEVFS_GETDRIVER: umockdev_ioctl_client_complete(client, -1, ENODATA); return TRUE;
      case USBDEVFS_SUBMITURB: return submit(client, arg);
      case USBDEVFS_REAPURB:
      case USBDEVFS_REAPURBNDELAY: return reap(client, arg);
      case USBDEVFS_DISCARDURB: {
        const gulong addr = *reinterpret_cast<gulong*>(arg->data);
        for (auto it = pending_.begin(); it != pending_.end(); ++it)
          if (it->data->client_addr == addr) {
            reinterpret_cast<usbdevfs_urb*>(it->data->data)->status = -ENOENT;
            done_.push_back(*it);
            pending_.erase(it);
            umockdev_ioctl_client_complete(client, 0, 0);
            return TRUE;
          }
        umockdev_ioctl_client_complete(client, -1, EINVAL);
        return TRUE;
      }
      default: return FALSE;
    }
  }

  gboolean submit(UMockdevIoctlClient* client, UMockdevIoctlData* arg) {
    UMockdevIoctlData* ud = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), nullptr);
    auto* urb = reinterpret_cast<usbdevfs_urb*>(ud->data);
    UMockdevIoctlData* bd =
        umockdev_ioctl_data_resolve(ud, offsetof(usbdevfs_urb, buffer), size_t(urb->buffer_length), nullptr);
    umockdev_ioctl_data_unref(bd);  // ud keeps it as its child
    auto* buf = static_cast<uint8_t*>(urb->buffer);
    urb->status = 0;
    urb->actual_length = 0;
    if (urb->type == USBDEVFS_URB_TYPE_CONTROL) {
      // Setup packet: bmRequestType, bRequest, wValue, wIndex, wLength (little-endian).
      ++control_;
      const int r = dev_.controlOut(buf[1], uint16_t(buf[2] | buf[3] << 8), uint16_t(buf[4] | buf[5] << 8), 100);
      if (r < 0) urb->status = -EPIPE;
      done_.push_back({ud});
    } else if (!(urb->endpoint & 0x80)) {
      const int n = dev_.bulkOut(urb->endpoint, std::span<const uint8_t>(buf, size_t(urb->buffer_length)), 100);
      if (n < 0) urb->status = -ENODEV;
      else urb->actual_length = n;
      done_.push_back({ud});
    } else {
      pending_.push_back({ud});
      max_in_flight_ = std::max<uint64_t>(max_in_flight_, pending_.size());
    }
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }

  gboolean reap(UMockdevIoctlClient* client, UMockdevIoctlData* arg) {
    // The device answers pending IN reads as soon as it has bytes.
    if (!pending_.empty()) {
      auto* urb = reinterpret_cast<usbdevfs_urb*>(pending_.front().data->data);
      const int n = dev_.bulkIn(urb->endpoint, std::span<uint8_t>(static_cast<uint8_t*>(urb->buffer), size_t(urb->buffer_length)), 0);
      if (n > 2 || n == -4) {
        if (n < 0) urb->status = -ENODEV;
        else urb->actual_length = n;
        done_.push_back(pending_.front());
        pending_.pop_front();
      }
    }
    if (done_.empty()) {
      umockdev_ioctl_client_complete(client, -1, EAGAIN);
      return TRUE;
    }
    Urb u = done_.front();
    done_.pop_front();
    UMockdevIoctlData* ptr = umockdev_ioctl_data_resolve(arg, 0, sizeof(gpointer), nullptr);
    umockdev_ioctl_data_set_ptr(ptr, 0, u.data);
    umockdev_ioctl_data_unref(ptr);
    umockdev_ioctl_data_unref(u.data);
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }

  FalconEmulator& dev_;
  std::mutex m_;
  std::deque<Urb> pending_, done_;
  uint64_t control_ = 0, max_in_flight_ = 0;
};

// The Falcon's sysfs entry: an FTDI FT232 with one interface and two bulk endpoints.
const char* kFalconSysfs =
    "P: /devices/pci0000:00/0000:00:14.0/usb1/1-6\n"
    "N: bus/usb/001/020\n"
    "E: SUBSYSTEM=usb\n"
    "E: DEVTYPE=usb_device\n"
    "E: DRIVER=usb\n"
    "E: BUSNUM=001\n"
    "E: DEVNUM=020\n"
    "E: DEVNAME=/dev/bus/usb/001/020\n"
    "A: busnum=1\\n\n"
    "A: devnum=20\\n\n"
    "A: speed=12\\n\n"
    "A: bConfigurationValue=1\\n\n"
    "H: descriptors=12011001000000080304"
    "48cb000401020301"
    "09022000010100802d"
    "0904000002ffffff02"
    "0705810240000007050202400000\n";

TEST(FalconUmockdev, RealLibusbBringsUpTheFalconAndStreamsBothWays) {
  test::TempDir dir;
  std::vector<uint8_t> image(700);
  for (size_t i = 0; i < image.size(); ++i) image[i] = uint8_t(i * 37 + 11);
  const std::string fw = dir.file("novint.bin");
  std::ofstream(fw, std::ios::binary).write(reinterpret_cast<const char*>(image.data()), std::streamsize(image.size()));

  FalconEmulator falcon(falcon::Geometry{}, image);
  falcon.setGrip({-6, 4, 118}, 0x2);
  falcon.setHomed(7);
  UsbfsBridge bridge(falcon);
  UMockdevTestbed* tb = umockdev_testbed_new();
  UMockdevIoctlBase* handler = umockdev_ioctl_base_new();
  g_signal_connect(handler, "handle-ioctl", G_CALLBACK(&UsbfsBridge::handle), &bridge);
  GError* e = nullptr;
  ASSERT_TRUE(umockdev_testbed_attach_ioctl(tb, "/dev/bus/usb/001/020", handler, &e)) << (e ? e->message : "");
  ASSERT_TRUE(umockdev_testbed_add_from_string(tb, kFalconSysfs, &e)) << (e ? e->message : "");
  {
    UsbProbeConfig c = UsbProbeConfig::parse(R"({"backend": "falcon", "timeout_ms": 200})", "f.json", ".");
    c.firmware = fw;
    FalconProbe probe(c);  // the real libusb transport
    ASSERT_NO_THROW(probe.open());
    EXPECT_TRUE(falcon.firmwareRunning());
    EXPECT_EQ(falcon.firmwareBytesReceived(), image.size());
    EXPECT_GE(bridge.controlRequests(), 10u);  // FTDI set-up went through control transfers
    ProbeState s;
    IoStatus st = IoStatus::kNoData;
    ASSERT_TRUE(test::eventually([&] { return (st = probe.read(s, monotonicNs())) == IoStatus::kOk; }, 5s)) << int(st);
    EXPECT_NEAR(s.position_mm.x, -6.0, 0.2);
    EXPECT_NEAR(s.position_mm.z, 118.0, 0.2);
    EXPECT_EQ(s.buttons, kButtonClutch);
    // Forces each millisecond, until the emulated Falcon has taken 20 commands and sent
    // 20 frames back.
    EXPECT_TRUE(test::eventually([&] {
      (void)probe.write(ProbeCommand{glm::dvec3(0, 0, 2.0)});
      return falcon.commandsReceived() > 20u && probe.frames() >= 20u;
    }));
    const falcon::Command c2 = falcon.lastCommand();
    EXPECT_TRUE(c2.motor[0] != 0 || c2.motor[1] != 0 || c2.motor[2] != 0);
    EXPECT_GT(falcon.commandsReceived(), 20u);
    EXPECT_GE(probe.frames(), 20u);
    EXPECT_GE(bridge.maxInFlight(), 2u);  // both streaming IN transfers were in flight
  }
  g_object_unref(handler);
  g_object_unref(tb);
}

}  // namespace
}  // namespace microsim
