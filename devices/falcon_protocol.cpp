#include "devices/falcon_protocol.h"

namespace microsim::falcon {
namespace {

constexpr uint8_t kStart = '<', kEnd = '>', kNibbleBase = 0x41;

void putWord(uint8_t* p, int16_t v) noexcept {
  const uint16_t u = uint16_t(v);
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(kNibbleBase + ((u >> (4 * i)) & 0xf));
}

bool nibble(uint8_t b, uint8_t& n) noexcept {
  if (b < kNibbleBase || b > kNibbleBase + 0xf) return false;
  n = uint8_t(b - kNibbleBase);
  return true;
}

bool getWord(const uint8_t* p, int16_t& v) noexcept {
  uint16_t u = 0;
  for (int i = 0; i < 4; ++i) {
    uint8_t n = 0;
    if (!nibble(p[i], n)) return false;
    u = uint16_t(u | (n << (4 * i)));
  }
  v = int16_t(u);
  return true;
}

}  // namespace

void encodeCommand(const Command& c, std::array<uint8_t, kFrameBytes>& out) noexcept {
  out[0] = kStart;
  for (int m = 0; m < 3; ++m) putWord(out.data() + 1 + 4 * m, c.motor[m]);
  out[13] = uint8_t(kNibbleBase + ((c.leds & 0xe) | (c.homing ? kHomingModeBit : 0)));
  out[14] = kNibbleBase;
  out[15] = kEnd;
}

void encodeReport(const Report& r, std::array<uint8_t, kFrameBytes>& out) noexcept {
  out[0] = kStart;
  for (int m = 0; m < 3; ++m) putWord(out.data() + 1 + 4 * m, r.encoder[m]);
  // Byte 13 holds a full byte offset by 0x41 in the device's replies: homing status
  // in bits 4-6 and the buttons in bits 0-3.
  out[13] = uint8_t(kNibbleBase + (((r.homed & 7) << 4) | (r.buttons & 0xf)));
  out[14] = kNibbleBase;
  out[15] = kEnd;
}

bool decodeCommand(std::span<const uint8_t, kFrameBytes> f, Command& out) noexcept {
  if (f[0] != kStart || f[15] != kEnd) return false;
  Command c;
  for (int m = 0; m < 3; ++m)
    if (!getWord(f.data() + 1 + 4 * m, c.motor[m])) return false;
  uint8_t flags = 0, spare = 0;
  if (!nibble(f[13], flags) || !nibble(f[14], spare)) return false;
  c.leds = flags & 0xe;
  c.homing = flags & kHomingModeBit;
  out = c;
  return true;
}

bool ReportStream::push(uint8_t b, Report& out) noexcept {
  if (fill_ == 0) {
    if (b == kStart) frame_[fill_++] = b;  // bytes between frames are skipped
    return false;
  }
  if (b == kStart && fill_ < kFrameBytes - 1) {
    ++c_.malformed;  // a frame cut short: start over at this one
    fill_ = 1;
    return false;
  }
  frame_[fill_++] = b;
  if (fill_ < kFrameBytes) return false;
  fill_ = 0;
  Report r;
  bool ok = frame_[15] == kEnd;
  for (int m = 0; ok && m < 3; ++m) ok = getWord(frame_.data() + 1 + 4 * m, r.encoder[m]);
  // The status byte spans 0x41..0xC0 (a full byte offset by 0x41).
  ok = ok && frame_[13] >= kNibbleBase && frame_[13] <= kNibbleBase + 0x7f && frame_[14] >= kNibbleBase &&
       frame_[14] <= kNibbleBase + 0xf;
  if (!ok) {
    ++c_.malformed;
    return false;
  }
  const uint8_t status = uint8_t(frame_[13] - kNibbleBase);
  r.homed = (status >> 4) & 7;
  r.buttons = status & 0xf;
  out = r;
  ++c_.frames;
  return true;
}

}  // namespace microsim::falcon
