#include "devices/falcon_setup.h"

#include <chrono>
#include <cstring>
#include <fstream>

#include "devices/falcon_protocol.h"
#include "devices/probe.h"

namespace microsim::falcon {
namespace {

void request(UsbPort& port, uint8_t req, uint16_t value, const char* what) {
  const int r = port.controlOut(req, value, 0, 1000);
  if (r < 0) throw DeviceError(std::string("Falcon: FTDI request failed (") + what + ", error " + std::to_string(r) + ")");
}

// Reads up to want payload bytes (modem-status bytes removed) within timeout_ms.
std::vector<uint8_t> readPayload(UsbPort& port, size_t want, int timeout_ms) {
  std::vector<uint8_t> got;
  uint8_t buf[kFtdiPacketBytes];
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (got.size() < want && std::chrono::steady_clock::now() < end) {
    const int n = port.bulkIn(ftdi::kInEndpoint, buf, 20);
    if (n < 0 && n != -7 /* LIBUSB_ERROR_TIMEOUT */) throw DeviceError("Falcon: read failed (error " + std::to_string(n) + ")");
    for (int i = 2; i < n; ++i) got.push_back(buf[i]);
  }
  return got;
}

void write(UsbPort& port, std::span<const uint8_t> data, const char* what) {
  const int n = port.bulkOut(ftdi::kOutEndpoint, data, 1000);
  if (n != int(data.size())) throw DeviceError(std::string("Falcon: write failed (") + what + ")");
}

void purge(UsbPort& port) {
  request(port, ftdi::kReset, ftdi::kPurgeRx, "purge rx");
  request(port, ftdi::kReset, ftdi::kPurgeTx, "purge tx");
}

}  // namespace

std::vector<uint8_t> readFirmware(const std::string& path) {
  if (path.empty())
    throw DeviceError(
        "Falcon: no firmware file: the Falcon needs its firmware loaded at every power-up; give --firmware FILE or "
        "\"firmware\" in the device config (novint.bin from Novint's drivers; see docs/INTEGRATING.md)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DeviceError("Falcon: cannot open firmware file " + path);
  std::vector<uint8_t> img((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (img.empty()) throw DeviceError("Falcon: firmware file " + path + " is empty");
  if (img.size() > (1u << 20)) throw DeviceError("Falcon: firmware file " + path + " is over 1 MiB: not a Falcon image");
  return img;
}

void setNormalMode(UsbPort& port) {
  request(port, ftdi::kLatency, 1, "latency timer");
  request(port, ftdi::kBaudRate, ftdi::kBaudNormal, "baud rate");
  purge(port);
}

bool firmwareRunning(UsbPort& port) {
  std::array<uint8_t, kFrameBytes> cmd{};
  encodeCommand(Command{}, cmd);
  ReportStream rs;
  for (int attempt = 0; attempt < 5; ++attempt) {
    write(port, cmd, "probe command");
    const std::vector<uint8_t> got = readPayload(port, kFrameBytes, 30);
    Report r;
    for (uint8_t b : got)
      if (rs.push(b, r)) return true;
  }
  return false;
}

void loadFirmware(UsbPort& port, std::span<const uint8_t> image) {
  purge(port);
  request(port, ftdi::kLatency, 16, "latency timer");  // the loader's echo needs the longer timer
  request(port, ftdi::kBaudRate, ftdi::kBaud9600, "baud rate");
  request(port, ftdi::kData, ftdi::kData8N1, "line format");
  request(port, ftdi::kFlowCtrl, 0, "flow control");
  request(port, ftdi::kModemCtrl, ftdi::kRtsLow, "RTS");
  request(port, ftdi::kModemCtrl, ftdi::kDtrLow, "DTR");
  request(port, ftdi::kModemCtrl, ftdi::kDtrHigh, "DTR");
  bool hello = false;
  for (int i = 0; i < 20 && !hello; ++i) {
    write(port, kHello, "loader hello");
    const std::vector<uint8_t> got = readPayload(port, sizeof kHelloReply, 100);
    hello = got.size() >= sizeof kHelloReply &&
            std::memcmp(got.data() + got.size() - sizeof kHelloReply, kHelloReply, sizeof kHelloReply) == 0;
  }
  if (!hello) throw DeviceError("Falcon: the boot loader does not answer (is the power supply connected?)");
  request(port, ftdi::kModemCtrl, ftdi::kDtrLow, "DTR");
  request(port, ftdi::kBaudRate, ftdi::kBaudLoader, "loader baud rate");
  const uint8_t a = 'A';
  write(port, std::span<const uint8_t>(&a, 1), "loader sync");
  const std::vector<uint8_t> sync = readPayload(port, 1, 200);
  if (sync.size() != 1 || sync[0] != 'A') throw DeviceError("Falcon: the boot loader did not echo its sync byte");
  // 62 bytes per write: one full-speed packet less the FTDI's two status bytes.
  constexpr size_t kChunk = 62;
  for (size_t at = 0; at < image.size(); at += kChunk) {
    const std::span<const uint8_t> chunk = image.subspan(at, std::min(kChunk, image.size() - at));
    write(port, chunk, "firmware");
    const std::vector<uint8_t> echo = readPayload(port, chunk.size(), 500);
    if (echo.size() != chunk.size())
      throw DeviceError("Falcon: firmware upload stalled at byte " + std::to_string(at + echo.size()) + " of " +
                        std::to_string(image.size()));
    for (size_t i = 0; i < chunk.size(); ++i)
      if (echo[i] != chunk[i])
        throw DeviceError("Falcon: firmware echo mismatch at byte " + std::to_string(at + i) + " (line noise? retry)");
  }
  setNormalMode(port);
}

}  // namespace microsim::falcon
