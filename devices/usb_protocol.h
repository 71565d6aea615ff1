#pragma once
// microsim's open probe protocol for custom USB force-feedback probes (specified in
// docs/USB_PROTOCOL.md): fixed-size little-endian packets with a sync word, a type,
// an 8-bit sequence number and a CRC-16/CCITT-FALSE. Decoding and encoding are
// noexcept, allocation-free and bounded: safe on the haptic or device thread.
#include <array>
#include <cstdint>
#include <span>

#include "devices/probe.h"

namespace microsim::usbproto {

inline constexpr uint8_t kSync0 = 0xA5, kSync1 = 0x5A;
inline constexpr uint8_t kTypeState = 0x01, kTypeForce = 0x02;
inline constexpr size_t kStateBytes = 32, kForceBytes = 16;

// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor).
uint16_t crc16(std::span<const uint8_t> data) noexcept;

struct StatePacket {
  uint8_t seq = 0;
  int32_t position_um[3] = {};
  uint16_t buttons = 0;   // bit 0 cut, bit 1 clutch
  uint16_t status = 0;    // bit 0 device fault (amplifier, over-temperature), bit 1 not homed
  uint32_t device_time_us = 0;
};

struct DecodeCounters {
  uint64_t ok = 0, short_packets = 0, bad_sync = 0, bad_type = 0, bad_crc = 0, out_of_order = 0, lost = 0;
  uint64_t rejected() const noexcept { return short_packets + bad_sync + bad_type + bad_crc + out_of_order; }
};

// Stateful: checks that sequence numbers advance (gaps of up to 127 are accepted
// and counted as lost packets; repeats and older packets are rejected).
class StateDecoder {
 public:
  [[nodiscard]] IoStatus decode(std::span<const uint8_t> bytes, StatePacket& out) noexcept;
  const DecodeCounters& counters() const noexcept { return c_; }
  void reset() noexcept { have_seq_ = false; }

 private:
  DecodeCounters c_;
  uint8_t last_seq_ = 0;
  bool have_seq_ = false;
};

// Writes a force command (mN per axis, saturated to int16; enable flag) into out.
void encodeForce(uint8_t seq, glm::dvec3 force_n, bool enable, std::array<uint8_t, kForceBytes>& out) noexcept;
// Builds a state packet (the device's side; tests and the fake device use it).
void encodeState(const StatePacket& p, std::array<uint8_t, kStateBytes>& out) noexcept;

}  // namespace microsim::usbproto
