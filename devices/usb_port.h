#pragma once
// One USB device as the USB probe backends see it: setup-time synchronous transfers
// (control and bulk, for configuration and firmware), then streaming: IN transfers
// kept in flight and resubmitted as they complete, and one OUT transfer reused for
// every command. Two implementations: UsbLink (libusb-1.0, devices/usb_link.h) and
// protocol-level emulators (devices/falcon_emulator.h) that let the backends run their
// real parsing and state logic without hardware.
//
// Threads: every call comes from the backend's device thread (never the haptic
// thread). open() and the synchronous transfers may block up to their timeout and
// allocate; after startStream() the transfers are allocated and send()/pump() do not
// allocate.
#include <cstdint>
#include <span>
#include <string>

namespace microsim {

enum class UsbEndpointType : uint8_t { kBulk, kInterrupt };

struct UsbStreamSpec {
  UsbEndpointType type = UsbEndpointType::kInterrupt;
  uint8_t in_endpoint = 0x81;
  int in_length = 64;     // bytes per IN transfer
  int in_flight = 2;      // IN transfers kept submitted (at least 1)
  uint8_t out_endpoint = 0x01;
  int out_length = 0;     // bytes per OUT transfer; 0: no OUT stream
  unsigned out_timeout_ms = 20;
};

// Receives each completed IN transfer's bytes (device thread, inside pump()).
class UsbInSink {
 public:
  virtual ~UsbInSink() = default;
  virtual void onIn(std::span<const uint8_t> bytes, int64_t now_ns) noexcept = 0;
};

class UsbPort {
 public:
  virtual ~UsbPort() = default;
  // Finds and opens the device and claims its interface. False (with why filled in)
  // when it is absent or cannot be opened; never throws.
  virtual bool open(std::string& why) = 0;
  // Cancels the transfers in flight, waits for them and closes. Safe when closed.
  virtual void close() noexcept = 0;
  virtual bool isOpen() const noexcept = 0;

  // Setup-time transfers; return bytes transferred (>= 0) or a negative libusb error.
  // controlOut: a vendor request to the device (bmRequestType 0x40), no data stage.
  virtual int controlOut(uint8_t request, uint16_t value, uint16_t index, unsigned timeout_ms) = 0;
  virtual int bulkOut(uint8_t endpoint, std::span<const uint8_t> data, unsigned timeout_ms) = 0;
  virtual int bulkIn(uint8_t endpoint, std::span<uint8_t> data, unsigned timeout_ms) = 0;

  // Streaming. startStream allocates the transfers (once per port, reused across
  // reconnections) and submits the IN transfers; false when a submit fails.
  virtual bool startStream(const UsbStreamSpec& spec, UsbInSink* sink) = 0;
  // Copies data into the OUT transfer and submits it; false when the previous one is
  // still in flight (the caller's next command supersedes this one) or on error.
  [[nodiscard]] virtual bool send(std::span<const uint8_t> data) noexcept = 0;
  // Runs completions for up to timeout_us [µs]; IN data goes to the sink.
  virtual void pump(int timeout_us) noexcept = 0;
  // True once a transfer or submit reported the device gone (cleared by open()).
  virtual bool lost() const noexcept = 0;
  // True when the device may have arrived since the last call (hotplug), or when the
  // port cannot tell (no hotplug): the caller then retries open() on its own schedule.
  virtual bool takeArrival() noexcept = 0;
};

}  // namespace microsim
