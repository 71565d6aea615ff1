#pragma once
// The Novint Falcon's wire format with the firmware from Novint's drivers
// (novint.bin), over its FTDI FT232 USB-serial chip. Both directions are 16-byte
// frames: '<', 14 payload bytes each carrying one nibble as 0x41 + n ('A'..'P'),
// '>'. Host to device: three int16 motor commands (4 nibbles each, least significant
// first), then LED bits and the homing-mode bit, then a spare nibble. Device to host:
// three int16 encoder counts the same way, then a byte with the homing status (bits
// 4-6, one per arm) and the grip buttons (bits 0-3), then a spare nibble.
// Every FTDI bulk IN packet (up to 64 bytes) starts with 2 modem-status bytes.
//
// Everything here is noexcept, allocation-free and bounded: safe on any thread.
#include <array>
#include <cstdint>
#include <span>

namespace microsim::falcon {

inline constexpr size_t kFrameBytes = 16;
inline constexpr size_t kFtdiPacketBytes = 64;
inline constexpr uint8_t kLedGreen = 0x2, kLedBlue = 0x4, kLedRed = 0x8;  // libnifalcon's names
inline constexpr uint8_t kHomingModeBit = 0x1;

struct Command {
  int16_t motor[3] = {};
  uint8_t leds = 0;     // kLed* bits
  bool homing = false;  // ask the firmware to find the encoders' index marks
};

struct Report {
  int16_t encoder[3] = {};
  uint8_t homed = 0;    // bit i: arm i has found its index mark
  uint8_t buttons = 0;  // grip buttons, bits 0-3
};

void encodeCommand(const Command& c, std::array<uint8_t, kFrameBytes>& out) noexcept;
void encodeReport(const Report& r, std::array<uint8_t, kFrameBytes>& out) noexcept;  // the device's side
// One whole frame; false when the framing or a nibble byte is wrong.
[[nodiscard]] bool decodeCommand(std::span<const uint8_t, kFrameBytes> f, Command& out) noexcept;

struct StreamCounters {
  uint64_t frames = 0, malformed = 0, short_packets = 0;
};

// Reassembles device-to-host frames from FTDI bulk IN transfers: strips the modem
// bytes of each 64-byte packet, scans for '<', and checks each frame's framing and
// nibbles. A frame broken by garbage is dropped and counted; scanning resumes at
// the next '<'.
class ReportStream {
 public:
  // Calls sink(report) for each complete frame; returns frames decoded.
  template <typename Sink>
  int feed(std::span<const uint8_t> transfer, Sink&& sink) noexcept {
    int n = 0;
    while (!transfer.empty()) {
      const size_t len = transfer.size() < kFtdiPacketBytes ? transfer.size() : kFtdiPacketBytes;
      if (len < 2) {
        ++c_.short_packets;
        break;
      }
      for (size_t i = 2; i < len; ++i) {
        Report r;
        if (push(transfer[i], r)) {
          sink(r);
          ++n;
        }
      }
      transfer = transfer.subspan(len);
    }
    return n;
  }
  // One payload byte (after the modem bytes); true when it completed a valid frame.
  [[nodiscard]] bool push(uint8_t b, Report& out) noexcept;
  const StreamCounters& counters() const noexcept { return c_; }
  void reset() noexcept { fill_ = 0; }

 private:
  std::array<uint8_t, kFrameBytes> frame_{};
  size_t fill_ = 0;
  StreamCounters c_;
};

}  // namespace microsim::falcon
