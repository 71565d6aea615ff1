#pragma once
// A custom force-feedback probe speaking microsim's USB protocol (docs/USB_PROTOCOL.md)
// over libusb (or any UsbPort). A device thread owns the port: it keeps the IN
// transfers in flight, decodes every state packet (CRC, sequence) and hands the
// newest state to the haptic thread through a triple buffer; it sends each new force
// command the haptic thread publishes the same way, in the one OUT transfer
// allocated at start. When the device goes away it reports the disconnect and opens
// it again when it comes back (hotplug, or a retry every 200 ms without hotplug).
// read()/write() on the haptic thread: a few atomics, no system call, no allocation.
#include <atomic>
#include <memory>
#include <thread>

#include "devices/lockfree/latest_value.h"
#include "devices/device_thread.h"
#include "devices/probe.h"
#include "devices/reading_track.h"
#include "devices/stream_watch.h"
#include "devices/usb_config.h"
#include "devices/usb_protocol.h"

namespace microsim {

class UsbProbe final : public ThreadedProbe, private UsbInSink {
 public:
  // port: the transport; null gives a UsbLink for the config's vendor/product id.
  explicit UsbProbe(UsbProbeConfig cfg, std::unique_ptr<UsbPort> port = nullptr);
  ~UsbProbe() override;
  void open() override;  // throws DeviceError with the reason when it cannot start
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override;
  IoStatus write(const ProbeCommand& cmd) noexcept override;
  void setSafe() noexcept override;

  // Device-thread counters (any thread).
  uint64_t packets() const noexcept { return packets_.load(std::memory_order_relaxed); }
  uint64_t rejected() const noexcept { return rejected_.load(std::memory_order_relaxed); }
  uint64_t lostPackets() const noexcept { return lost_.load(std::memory_order_relaxed); }
  uint64_t reconnects() const noexcept { return reconnects_.load(std::memory_order_relaxed); }
  // The newest valid packet's position [µm] (diagnostics and tests; any thread).
  std::array<int32_t, 3> lastPositionUm() const noexcept {
    return {last_um_[0].load(std::memory_order_relaxed), last_um_[1].load(std::memory_order_relaxed),
            last_um_[2].load(std::memory_order_relaxed)};
  }

 private:
  struct Snapshot {
    usbproto::StatePacket state;
    int64_t received_ns = 0;  // CLOCK_MONOTONIC of the newest valid packet
    uint64_t valid = 0, rejected = 0;
    bool connected = false;
  };
  struct Force {
    double f[3] = {};
    bool enable = false;
    uint64_t seq = 0;
  };
  void onIn(std::span<const uint8_t> bytes, int64_t now_ns) noexcept override;
  void deviceThread();
  bool connect(std::string& why);  // device thread

  UsbProbeConfig cfg_;
  std::unique_ptr<UsbPort> port_;
  usbproto::StateDecoder decoder_;  // device thread
  Snapshot dev_snap_;               // device thread
  LatestValue<Snapshot> in_;
  LatestValue<Force> out_;
  std::atomic<uint64_t> packets_{0}, rejected_{0}, lost_{0}, reconnects_{0};
  std::atomic<int32_t> last_um_[3] = {};
  // Haptic thread state.
  StreamWatch watch_;
  uint64_t force_seq_ = 0;
  ReadingTrack track_;  // the position, its velocity and the reading's sequence
};

}  // namespace microsim
