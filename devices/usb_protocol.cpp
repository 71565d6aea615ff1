#include "devices/usb_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace microsim::usbproto {
namespace {

void put16(uint8_t* p, uint16_t v) noexcept {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
}
void put32(uint8_t* p, uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}
uint16_t get16(const uint8_t* p) noexcept { return uint16_t(p[0] | (p[1] << 8)); }
uint32_t get32(const uint8_t* p) noexcept {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

}  // namespace

uint16_t crc16(std::span<const uint8_t> data) noexcept {
  uint16_t crc = 0xFFFF;
  for (uint8_t b : data) {
    crc = uint16_t(crc ^ (uint16_t(b) << 8));
    for (int i = 0; i < 8; ++i) crc = (crc & 0x8000) ? uint16_t((crc << 1) ^ 0x1021) : uint16_t(crc << 1);
  }
  return crc;
}

IoStatus StateDecoder::decode(std::span<const uint8_t> b, StatePacket& out) noexcept {
  if (b.size() < kStateBytes) return ++c_.short_packets, IoStatus::kMalformed;
  if (b[0] != kSync0 || b[1] != kSync1) return ++c_.bad_sync, IoStatus::kMalformed;
  if (b[2] != kTypeState) return ++c_.bad_type, IoStatus::kMalformed;
  if (crc16(b.first(kStateBytes - 2)) != get16(b.data() + kStateBytes - 2)) return ++c_.bad_crc, IoStatus::kMalformed;
  const uint8_t seq = b[3];
  if (have_seq_) {
    const uint8_t diff = uint8_t(seq - last_seq_);
    if (diff == 0 || diff > 127) return ++c_.out_of_order, IoStatus::kMalformed;
    c_.lost += diff - 1u;
  }
  have_seq_ = true;
  last_seq_ = seq;
  out.seq = seq;
  for (int a = 0; a < 3; ++a) out.position_um[a] = int32_t(get32(b.data() + 4 + 4 * a));
  out.buttons = get16(b.data() + 16);
  out.status = get16(b.data() + 18);
  out.device_time_us = get32(b.data() + 20);
  ++c_.ok;
  return IoStatus::kOk;
}

void encodeForce(uint8_t seq, glm::dvec3 f, bool enable, std::array<uint8_t, kForceBytes>& out) noexcept {
  out.fill(0);
  out[0] = kSync0;
  out[1] = kSync1;
  out[2] = kTypeForce;
  out[3] = seq;
  for (int a = 0; a < 3; ++a) {
    const double mn = std::isfinite(f[a]) ? std::clamp(std::round(f[a] * 1000.0), -32768.0, 32767.0) : 0.0;
    put16(out.data() + 4 + 2 * a, uint16_t(int16_t(mn)));
  }
  put16(out.data() + 10, enable ? 1 : 0);
  put16(out.data() + 14, crc16(std::span<const uint8_t>(out.data(), kForceBytes - 2)));
}

void encodeState(const StatePacket& p, std::array<uint8_t, kStateBytes>& out) noexcept {
  out.fill(0);
  out[0] = kSync0;
  out[1] = kSync1;
  out[2] = kTypeState;
  out[3] = p.seq;
  for (int a = 0; a < 3; ++a) put32(out.data() + 4 + 4 * a, uint32_t(p.position_um[a]));
  put16(out.data() + 16, p.buttons);
  put16(out.data() + 18, p.status);
  put32(out.data() + 20, p.device_time_us);
  put16(out.data() + kStateBytes - 2, crc16(std::span<const uint8_t>(out.data(), kStateBytes - 2)));
}

}  // namespace microsim::usbproto
