#include "devices/falcon_emulator.h"

#include <cmath>
#include <cstring>
#include <thread>

#include "devices/falcon_setup.h"
#include "devices/probe.h"

namespace microsim {
namespace {

constexpr int kErrorNoDevice = -4, kErrorTimeout = -7;  // libusb's codes

}  // namespace

FalconEmulator::FalconEmulator(falcon::Geometry g, std::vector<uint8_t> expected)
    : g_(g), expected_(std::move(expected)) {}

void FalconEmulator::setGrip(const glm::dvec3& p, uint8_t buttons) {
  std::lock_guard l(m_);
  grip_ = p;
  buttons_ = buttons;
}
void FalconEmulator::setEncoders(const std::array<int16_t, 3>& counts, uint8_t buttons) {
  std::lock_guard l(m_);
  encoders_ = counts;
  buttons_ = buttons;
}
void FalconEmulator::setHomed(uint8_t arms) {
  std::lock_guard l(m_);
  homed_ = arms & 7;
}
void FalconEmulator::setFirmwareRunning() {
  std::lock_guard l(m_);
  running_ = true;
  baud_ = falcon::ftdi::kBaudNormal;
}
void FalconEmulator::unplug() {
  std::lock_guard l(m_);
  present_ = false;
  running_ = false;  // power gone: the firmware is lost
  homed_ = 0;
  stage_ = 0;
  if (open_) lost_ = true;
}
void FalconEmulator::plugIn() {
  std::lock_guard l(m_);
  present_ = true;
}
void FalconEmulator::corruptNextReply() {
  std::lock_guard l(m_);
  corrupt_reply_ = true;
}
void FalconEmulator::corruptFirmwareEcho(bool on) {
  std::lock_guard l(m_);
  corrupt_echo_ = on;
}
bool FalconEmulator::firmwareRunning() const {
  std::lock_guard l(m_);
  return running_;
}
size_t FalconEmulator::firmwareBytesReceived() const {
  std::lock_guard l(m_);
  return image_.size();
}
int FalconEmulator::firmwareLoads() const {
  std::lock_guard l(m_);
  return loads_;
}
falcon::Command FalconEmulator::lastCommand() const {
  std::lock_guard l(m_);
  return last_;
}
uint64_t FalconEmulator::commandsReceived() const {
  std::lock_guard l(m_);
  return commands_;
}

bool FalconEmulator::open(std::string& why) {
  std::lock_guard l(m_);
  if (!present_) {
    why = "no USB device 0403:cb48 (emulated Falcon unplugged)";
    return false;
  }
  open_ = true;
  lost_ = false;
  rx_size_ = 0;
  cmd_fill_ = 0;
  return true;
}

void FalconEmulator::close() noexcept {
  std::lock_guard l(m_);
  open_ = false;
  sink_ = nullptr;
}

bool FalconEmulator::isOpen() const noexcept {
  std::lock_guard l(m_);
  return open_;
}

bool FalconEmulator::lost() const noexcept {
  std::lock_guard l(m_);
  return lost_;
}

int FalconEmulator::controlOut(uint8_t request, uint16_t value, uint16_t, unsigned) {
  std::lock_guard l(m_);
  if (!open_ || lost_) return kErrorNoDevice;
  namespace f = falcon::ftdi;
  switch (request) {
    case f::kReset:
      if (value == f::kPurgeRx || value == 0) rx_size_ = 0;
      cmd_fill_ = 0;
      break;
    case f::kModemCtrl:
      if (value & 0x0100) {
        const bool high = value & 1;
        if (high && !dtr_ && baud_ == f::kBaud9600 && !running_) stage_ = 1;  // DTR edge resets into the loader
        dtr_ = high;
      }
      break;
    case f::kBaudRate:
      baud_ = value;
      if (value == f::kBaudNormal && stage_ == 2) {
        // Leaving the loader: the firmware starts if the whole image arrived.
        running_ = !image_.empty() && (expected_.empty() || image_ == expected_);
        if (running_) ++loads_;
        stage_ = 0;
      }
      break;
    default: break;  // data format, flow control, latency timer: accepted
  }
  return 0;
}

void FalconEmulator::queue(std::span<const uint8_t> data) {
  for (uint8_t b : data) {
    if (rx_size_ == rx_.size()) return;  // the FTDI's buffer overflows: bytes are lost
    rx_[(rx_head_ + rx_size_++) % rx_.size()] = b;
  }
}

size_t FalconEmulator::take(uint8_t* out, size_t max) {
  size_t n = 0;
  for (; n < max && rx_size_ > 0; ++n, --rx_size_) {
    out[n] = rx_[rx_head_];
    rx_head_ = (rx_head_ + 1) % rx_.size();
  }
  return n;
}

void FalconEmulator::receive(std::span<const uint8_t> data) {
  namespace f = falcon::ftdi;
  if (!running_) {
    if (stage_ == 1 && baud_ == f::kBaud9600 && data.size() == sizeof falcon::kHello &&
        std::memcmp(data.data(), falcon::kHello, data.size()) == 0) {
      queue(falcon::kHelloReply);
    } else if (stage_ == 1 && baud_ == f::kBaudLoader && data.size() == 1 && data[0] == 'A') {
      queue(data);
      image_.clear();
      stage_ = 2;
    } else if (stage_ == 2 && baud_ == f::kBaudLoader) {
      image_.insert(image_.end(), data.begin(), data.end());
      std::vector<uint8_t> echo(data.begin(), data.end());
      if (corrupt_echo_ && !echo.empty()) echo[echo.size() / 2] ^= 0x5a;
      queue(echo);
    }
    return;  // without firmware nothing else answers
  }
  if (baud_ != f::kBaudNormal) return;
  for (uint8_t b : data) {
    if (cmd_fill_ == 0 && b != '<') continue;
    cmd_[cmd_fill_++] = b;
    if (cmd_fill_ < cmd_.size()) continue;
    cmd_fill_ = 0;
    falcon::Command c;
    if (!falcon::decodeCommand(cmd_, c)) continue;
    last_ = c;
    ++commands_;
    falcon::Report r;
    r.homed = homed_;
    r.buttons = buttons_;
    glm::dvec3 theta;
    if (encoders_)
      for (int i = 0; i < 3; ++i) r.encoder[i] = (*encoders_)[size_t(i)];
    else if (falcon::inverse(g_, grip_, theta))
      for (int i = 0; i < 3; ++i)
        r.encoder[i] = int16_t(std::lround((theta[i] - g_.angle_at_zero_deg * 3.14159265358979323846 / 180.0) *
                                           g_.counts_per_revolution / (2.0 * 3.14159265358979323846)));
    std::array<uint8_t, falcon::kFrameBytes> frame{};
    falcon::encodeReport(r, frame);
    if (corrupt_reply_) {
      frame[5] = 0x13;  // not a nibble byte
      corrupt_reply_ = false;
    }
    queue(frame);
  }
}

int FalconEmulator::bulkOut(uint8_t endpoint, std::span<const uint8_t> data, unsigned) {
  std::lock_guard l(m_);
  if (!open_ || lost_) return kErrorNoDevice;
  if (endpoint != falcon::ftdi::kOutEndpoint) return -9;  // LIBUSB_ERROR_PIPE
  receive(data);
  return int(data.size());
}

int FalconEmulator::bulkIn(uint8_t endpoint, std::span<uint8_t> data, unsigned timeout_ms) {
  {
    std::lock_guard l(m_);
    if (!open_ || lost_) return kErrorNoDevice;
    if (endpoint != falcon::ftdi::kInEndpoint || data.size() < 2) return -9;
    if (rx_size_ > 0) {
      data[0] = 0x31;  // FTDI modem status, line status
      data[1] = 0x60;
      return int(2 + take(data.data() + 2, std::min(data.size(), falcon::kFtdiPacketBytes) - 2));
    }
  }
  // Nothing to say: the FTDI still sends its two status bytes after the latency timer.
  std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 1u)));
  data[0] = 0x31;
  data[1] = 0x60;
  return timeout_ms == 0 ? kErrorTimeout : 2;
}

bool FalconEmulator::startStream(const UsbStreamSpec&, UsbInSink* sink) {
  std::lock_guard l(m_);
  if (!open_ || lost_) return false;
  sink_ = sink;
  return true;
}

bool FalconEmulator::send(std::span<const uint8_t> data) noexcept {
  std::lock_guard l(m_);
  if (!open_ || lost_) {
    if (open_) lost_ = true;
    return false;
  }
  receive(data);
  return true;
}

void FalconEmulator::pump(int timeout_us) noexcept {
  uint8_t buf[falcon::kFtdiPacketBytes];
  size_t n = 0;
  UsbInSink* sink = nullptr;
  {
    std::lock_guard l(m_);
    if (open_ && !lost_ && rx_size_ > 0 && sink_) {
      buf[0] = 0x31;
      buf[1] = 0x60;
      n = 2 + take(buf + 2, sizeof buf - 2);
      sink = sink_;
    }
  }
  if (sink) {
    sink->onIn(std::span<const uint8_t>(buf, n), monotonicNs());
    return;
  }
  std::this_thread::sleep_for(std::chrono::microseconds(std::min(timeout_us, 1000)));
}

}  // namespace microsim
