#pragma once
// A generic HID probe through hidapi (hidraw backend), mapped by a config file
// (devices/hid_map.h). A device thread owns every hidapi call: it reads reports with a
// short timeout, decodes them and hands the newest state to the haptic thread through
// a triple buffer, writes force commands the haptic thread publishes the same way,
// and reconnects by itself when the device comes back. So read()/write() on the
// haptic thread are a few atomic operations: no system call, no allocation, no lock.
// In rate mode (the SpaceMouse family) the axes are velocities integrated per tick.
// With the map's timeout_ms (a device that streams), read() watches the stream as the
// USB probes do (devices/stream_watch.h): no valid report for the timeout is a fault,
// and between reports it says kNoData, so that the loop holds the last state. The
// velocity is estimated from the reports and their arrival times, low-pass filtered
// (5 ms), never from ticks on which nothing new came.
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "devices/device_thread.h"
#include "devices/hid_map.h"
#include "devices/lockfree/latest_value.h"
#include "devices/stream_watch.h"

namespace microsim {

struct HidDeviceInfo {
  std::string path, manufacturer, product;
  uint16_t vendor_id = 0, product_id = 0;
  int usage_page = -1, usage = -1, interface_number = -1;
};

// Lists hidraw devices (setup time; allocates).
std::vector<HidDeviceInfo> listHidDevices();

class HidProbe final : public ThreadedProbe {
 public:
  // path: a hidraw node to use, or empty to take the first device the map matches.
  explicit HidProbe(HidMap map, std::string path = {});
  ~HidProbe() override;
  void open() override;  // throws DeviceError when no matching device is found
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override;
  IoStatus write(const ProbeCommand& cmd) noexcept override;
  void setSafe() noexcept override;

  // Device thread counters (any thread).
  uint64_t reportsRead() const noexcept { return reports_.load(std::memory_order_relaxed); }
  uint64_t malformed() const noexcept { return malformed_.load(std::memory_order_relaxed); }
  uint64_t reconnects() const noexcept { return reconnects_.load(std::memory_order_relaxed); }
  uint64_t outputsDropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  const std::string& path() const noexcept { return path_; }
  // Setup, before open(): a position-mode device's reading is held to the config's
  // workspace (the default, for sessions). The bench turns that off, to see a reading
  // that a wrong sign, offset or scale puts outside it.
  void clampToWorkspace(bool on) noexcept { clamp_ = on; }

 private:
  bool clamp_ = true;
  struct Snapshot {
    HidInput input;
    uint64_t reports = 0, malformed = 0;
    int64_t received_ns = 0;  // devices/clock.h: when the newest valid report came
    bool connected = false;
  };
  struct Force {
    double f[3] = {};
    uint64_t seq = 0;
  };
  void deviceThread();
  bool connect();  // device thread
  bool by_match_ = false;    // found by the map's match: re-enumerate on reconnect
  std::string current_;      // the node in use (device thread)

  HidMap map_;
  std::string path_;
  LatestValue<Snapshot> in_;
  LatestValue<Force> out_;
  std::atomic<uint64_t> reports_{0}, malformed_{0}, reconnects_{0}, dropped_{0};
  void* dev_ = nullptr;  // hid_device*, device thread only
  int out_fd_ = -1;      // non-blocking node for output reports (device thread)
  void disconnect();     // device thread
  // Haptic thread state.
  Snapshot last_;
  uint64_t seen_malformed_ = 0, seen_reports_ = 0, force_seq_ = 0, seq_ = 0;
  glm::dvec3 position_{0.0}, velocity_{0.0};
  int64_t last_ns_ = 0, report_ns_ = 0, report_interval_ns_ = 0;
  StreamWatch watch_;
};

}  // namespace microsim
