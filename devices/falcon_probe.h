#pragma once
// The Novint Falcon (0403:cb48) over libusb, the same way as the USB probe: a device
// thread brings the Falcon up (loads the user's firmware file when the Falcon has
// none, which is after every power-up), then streams 16-byte frames at ~1 kHz with
// a bulk IN transfer kept in flight and one OUT transfer reused for every command.
// The haptic thread reads the newest encoder frame through a triple buffer, turns it
// into a grip position (devices/falcon_kinematics.h) and publishes motor commands
// from the force through J^T. Until the three arms have homed (push the grip in and
// pull it out after power-up) the probe reports a device fault and commands zero
// force. If the haptic thread stops publishing for 10 ms the device thread itself
// commands zero force. Unplugging is reported; plugging back in reloads the firmware.
#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "devices/falcon_kinematics.h"
#include "devices/falcon_protocol.h"
#include "devices/lockfree/latest_value.h"
#include "devices/device_thread.h"
#include "devices/probe.h"
#include "devices/reading_track.h"
#include "devices/stream_watch.h"
#include "devices/usb_config.h"

namespace microsim {

class FalconProbe final : public ThreadedProbe, private UsbInSink {
 public:
  // port: the transport; null gives a UsbLink for the config's ids.
  explicit FalconProbe(UsbProbeConfig cfg, std::unique_ptr<UsbPort> port = nullptr);
  ~FalconProbe() override;
  void open() override;  // throws DeviceError: not found, no/bad firmware file, upload failed
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override;
  IoStatus write(const ProbeCommand& cmd) noexcept override;
  void setSafe() noexcept override;

  uint64_t frames() const noexcept { return frames_.load(std::memory_order_relaxed); }
  uint64_t malformed() const noexcept { return malformed_.load(std::memory_order_relaxed); }
  uint64_t reconnects() const noexcept { return reconnects_.load(std::memory_order_relaxed); }
  uint64_t firmwareLoads() const noexcept { return loads_.load(std::memory_order_relaxed); }
  uint64_t watchdogStops() const noexcept { return watchdog_.load(std::memory_order_relaxed); }

 private:
  struct Snapshot {
    falcon::Report report;
    int64_t received_ns = 0;
    uint64_t frames = 0, malformed = 0;
    bool connected = false;
  };
  struct Motors {
    int16_t m[3] = {};
    bool safe = true;
    uint64_t seq = 0;
  };
  void onIn(std::span<const uint8_t> bytes, int64_t now_ns) noexcept override;
  void bringUp();   // device thread (and open()): firmware, normal mode, stream; throws DeviceError
  void deviceThread();

  UsbProbeConfig cfg_;
  std::unique_ptr<UsbPort> port_;
  std::vector<uint8_t> firmware_;  // read once at open()
  falcon::ReportStream stream_;    // device thread
  Snapshot dev_snap_;              // device thread
  LatestValue<Snapshot> in_;
  LatestValue<Motors> out_;
  std::atomic<uint64_t> frames_{0}, malformed_{0}, reconnects_{0}, loads_{0}, watchdog_{0};
  // Haptic thread state.
  StreamWatch watch_;
  uint64_t motor_seq_ = 0;
  ReadingTrack track_;  // the position, its velocity and the reading's sequence
  glm::dvec3 theta_{0.0};
  bool pose_valid_ = false;
};

}  // namespace microsim
