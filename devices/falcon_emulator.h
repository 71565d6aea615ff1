#pragma once
// A Novint Falcon emulated at the USB level: a UsbPort that answers as the Falcon's
// FTDI chip and boot loader do (vendor requests, the hello handshake at 9600 baud,
// the sync byte and byte-for-byte echo of the firmware upload) and, once the firmware
// runs, answers every 16-byte command frame with an encoder frame computed from an
// emulated grip position through the same linkage model. It forgets its firmware
// when "unplugged", as a real Falcon does at power-down. Shipped so that the Falcon
// backend's real setup, framing and kinematics code runs in CI and on machines
// without the device (the USB layer itself is tested against umockdev through
// UsbLink). Thread-safe: the test or scenario thread moves the grip while the
// backend's device thread talks to it.
#include <array>
#include <mutex>
#include <optional>
#include <vector>

#include "devices/falcon_kinematics.h"
#include "devices/falcon_protocol.h"
#include "devices/usb_port.h"

namespace microsim {

class FalconEmulator final : public UsbPort {
 public:
  // expected_firmware: the image the emulated loader accepts (any non-empty image
  // when empty).
  explicit FalconEmulator(falcon::Geometry g = {}, std::vector<uint8_t> expected_firmware = {});

  // The emulated world (any thread).
  void setGrip(const glm::dvec3& position_mm, uint8_t buttons = 0);
  // Reports these encoder counts from now on, whatever the grip: the arms placed by
  // their angles, with no kinematics in between (for tests against published figures).
  void setEncoders(const std::array<int16_t, 3>& counts, uint8_t buttons = 0);
  void setHomed(uint8_t arms);            // bit per arm
  void setFirmwareRunning();              // as if another program had loaded it since power-up
  void unplug();                          // cable out: transfers fail, firmware lost
  void plugIn();
  void corruptNextReply();                // garbage in the next encoder frame
  void corruptFirmwareEcho(bool on);      // the loader echoes a wrong byte
  bool firmwareRunning() const;
  size_t firmwareBytesReceived() const;
  int firmwareLoads() const;
  falcon::Command lastCommand() const;
  uint64_t commandsReceived() const;

  // UsbPort (the backend's device thread).
  bool open(std::string& why) override;
  void close() noexcept override;
  bool isOpen() const noexcept override;
  int controlOut(uint8_t request, uint16_t value, uint16_t index, unsigned timeout_ms) override;
  int bulkOut(uint8_t endpoint, std::span<const uint8_t> data, unsigned timeout_ms) override;
  int bulkIn(uint8_t endpoint, std::span<uint8_t> data, unsigned timeout_ms) override;
  bool startStream(const UsbStreamSpec& spec, UsbInSink* sink) override;
  bool send(std::span<const uint8_t> data) noexcept override;
  void pump(int timeout_us) noexcept override;
  bool lost() const noexcept override;
  bool takeArrival() noexcept override { return true; }

 private:
  void receive(std::span<const uint8_t> data);  // host -> device bytes (lock held)
  void queue(std::span<const uint8_t> data);    // device -> host bytes (lock held)
  size_t take(uint8_t* out, size_t max);        // lock held

  mutable std::mutex m_;
  falcon::Geometry g_;
  std::vector<uint8_t> expected_, image_;
  std::array<uint8_t, 4096> rx_{};  // device -> host ring
  size_t rx_head_ = 0, rx_size_ = 0;
  std::array<uint8_t, falcon::kFrameBytes> cmd_{};
  size_t cmd_fill_ = 0;
  glm::dvec3 grip_{0.0, 0.0, 110.0};
  std::optional<std::array<int16_t, 3>> encoders_;  // setEncoders: reported as they are
  uint8_t buttons_ = 0, homed_ = 0;
  bool present_ = true, open_ = false, lost_ = false, running_ = false, corrupt_reply_ = false, corrupt_echo_ = false;
  bool dtr_ = false;
  int stage_ = 0;  // loader: 0 idle, 1 hello answered, 2 receiving the image
  uint16_t baud_ = 0;
  int loads_ = 0;
  falcon::Command last_;
  uint64_t commands_ = 0;
  UsbInSink* sink_ = nullptr;
};

}  // namespace microsim
