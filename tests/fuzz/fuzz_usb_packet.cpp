// Fuzzes the USB device-report decoders. The first byte picks one:
//   even: the microsim USB protocol's state decoder, fed the rest as a stream of
//         32-byte packets (sequence-number handling is exercised too);
//   odd:  the Novint Falcon's frame reassembly, fed the rest as FTDI bulk IN
//         transfers of up to 64 bytes (modem bytes, framing, nibbles), followed by
//         the command decoder on each 16-byte window.
#include <algorithm>
#include <span>

#include "devices/falcon_protocol.h"
#include "devices/usb_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool falcon = data[0] & 1;
  ++data;
  --size;
  if (!falcon) {
    microsim::usbproto::StateDecoder d;
    microsim::usbproto::StatePacket p;
    for (size_t at = 0; at < size; at += microsim::usbproto::kStateBytes)
      (void)d.decode(std::span<const uint8_t>(data + at, std::min(size - at, microsim::usbproto::kStateBytes)), p);
    return 0;
  }
  microsim::falcon::ReportStream s;
  uint64_t frames = 0;
  for (size_t at = 0; at < size; at += microsim::falcon::kFtdiPacketBytes)
    s.feed(std::span<const uint8_t>(data + at, std::min(size - at, microsim::falcon::kFtdiPacketBytes)),
           [&](const microsim::falcon::Report& r) { frames += r.homed <= 7 ? 1 : 0; });
  if (frames != s.counters().frames) __builtin_trap();
  microsim::falcon::Command c;
  for (size_t at = 0; at + microsim::falcon::kFrameBytes <= size; ++at)
    (void)microsim::falcon::decodeCommand(std::span<const uint8_t, microsim::falcon::kFrameBytes>(data + at, 16), c);
  return 0;
}
