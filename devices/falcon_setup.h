#pragma once
// Bringing up a Novint Falcon over its FTDI chip: the FTDI vendor requests, the
// firmware loader handshake and upload (the Falcon forgets its firmware at every
// power-up; the image is the user's own copy of novint.bin from Novint's drivers),
// and the switch to the ~1 kHz normal mode. Device thread (setup time): blocks for up
// to a few seconds, allocates, throws DeviceError with what failed.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "devices/usb_port.h"

namespace microsim::falcon {

// FTDI FT232 vendor requests (bmRequestType 0x40) and the values the Falcon uses.
namespace ftdi {
inline constexpr uint8_t kReset = 0, kModemCtrl = 1, kFlowCtrl = 2, kBaudRate = 3, kData = 4, kLatency = 9;
inline constexpr uint16_t kPurgeRx = 1, kPurgeTx = 2;
inline constexpr uint16_t kDtrHigh = 0x0101, kDtrLow = 0x0100, kRtsLow = 0x0200;
inline constexpr uint16_t kBaud9600 = 0x4138, kBaudLoader = 0x0015, kBaudNormal = 0x0002;  // 3 MHz divisors
inline constexpr uint16_t kData8N1 = 8;
inline constexpr uint8_t kOutEndpoint = 0x02, kInEndpoint = 0x81;
}  // namespace ftdi

// The loader handshake bytes: the host sends kHello at 9600 baud and the Falcon's
// boot loader answers kHelloReply; at the loader baud rate it echoes 'A'.
inline constexpr uint8_t kHello[3] = {0x0a, 0x43, 0x0d};
inline constexpr uint8_t kHelloReply[4] = {0x0a, 0x44, 0x2c, 0x0d};

// Reads a firmware image; throws DeviceError naming the file when it is missing,
// empty or implausibly large.
std::vector<uint8_t> readFirmware(const std::string& path);
// Normal mode: 1 ms latency timer, ~1.5 Mbaud, buffers purged.
void setNormalMode(UsbPort& port);
// True when firmware answers a command frame (it is already loaded).
bool firmwareRunning(UsbPort& port);
// Loader handshake, then the image in chunks, each echoed back and compared.
void loadFirmware(UsbPort& port, std::span<const uint8_t> image);

}  // namespace microsim::falcon
