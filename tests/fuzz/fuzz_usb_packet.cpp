// Fuzzes the USB probe protocol's state decoder: the input is a stream of packets
// fed to one decoder, so sequence-number handling is exercised too.
#include <span>

#include "devices/usb_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  microsim::usbproto::StateDecoder d;
  microsim::usbproto::StatePacket p;
  for (size_t at = 0; at < size; at += microsim::usbproto::kStateBytes)
    (void)d.decode(std::span<const uint8_t>(data + at, std::min(size - at, microsim::usbproto::kStateBytes)), p);
  return 0;
}
