#include "devices/falcon_probe.h"

#include "devices/device_thread.h"

#include <chrono>

#include "devices/falcon_setup.h"
#include "devices/port_upkeep.h"
#include "devices/usb_link.h"

namespace microsim {
namespace {

constexpr int64_t kSendPeriodNs = 1000000;   // one command per millisecond
constexpr int64_t kWatchdogNs = 10000000;    // haptic silence before the device thread zeroes the force
constexpr uint8_t kAllHomed = 7;

}  // namespace

FalconProbe::FalconProbe(UsbProbeConfig cfg, std::unique_ptr<UsbPort> port)
    : cfg_(std::move(cfg)), port_(std::move(port)), watch_(cfg_.timeout_ms) {
  if (!port_) port_ = std::make_unique<UsbLink>(cfg_.vendor_id, cfg_.product_id, cfg_.interface_number);
  describe(cfg_.name, cfg_.workspace_min_mm, cfg_.workspace_max_mm, cfg_.max_force_n, cfg_.max_stiffness_n_per_mm);
}

FalconProbe::~FalconProbe() {
  stopDeviceThread();
  port_->close();
}

void FalconProbe::bringUp() {
  std::string why;
  if (!port_->open(why)) throw DeviceError("Falcon: " + why);
  try {
    falcon::setNormalMode(*port_);
    if (!falcon::firmwareRunning(*port_)) {
      if (firmware_.empty()) firmware_ = falcon::readFirmware(cfg_.firmware);
      falcon::loadFirmware(*port_, firmware_);
      loads_.fetch_add(1, std::memory_order_relaxed);
      if (!falcon::firmwareRunning(*port_))
        throw DeviceError("Falcon: no answer after the firmware upload (is " + cfg_.firmware + " the Falcon's firmware?)");
    }
    stream_.reset();
    UsbStreamSpec spec;
    spec.type = UsbEndpointType::kBulk;
    spec.in_endpoint = falcon::ftdi::kInEndpoint;
    spec.in_length = int(falcon::kFtdiPacketBytes);
    spec.in_flight = cfg_.in_flight;
    spec.out_endpoint = falcon::ftdi::kOutEndpoint;
    spec.out_length = int(falcon::kFrameBytes);
    if (!port_->startStream(spec, this)) throw DeviceError("Falcon: cannot start the bulk transfers");
  } catch (...) {
    port_->close();
    throw;
  }
}

void FalconProbe::open() {
  bringUp();
  dev_snap_.connected = true;
  in_.publish(dev_snap_);
  startDeviceThread([this] { deviceThread(); });
}

void FalconProbe::onIn(std::span<const uint8_t> bytes, int64_t now_ns) noexcept {
  const uint64_t bad0 = stream_.counters().malformed;
  const int n = stream_.feed(bytes, [&](const falcon::Report& r) {
    dev_snap_.report = r;
    dev_snap_.received_ns = now_ns;
    ++dev_snap_.frames;
  });
  const uint64_t bad = stream_.counters().malformed - bad0;
  dev_snap_.malformed += bad;
  if (n > 0) frames_.fetch_add(uint64_t(n), std::memory_order_relaxed);
  if (bad > 0) malformed_.fetch_add(bad, std::memory_order_relaxed);
  if (n > 0 || bad > 0) in_.publish(dev_snap_);
}

void FalconProbe::deviceThread() {
  std::array<uint8_t, falcon::kFrameBytes> frame{};
  int64_t last_send = 0, last_new = monotonicNs();
  uint64_t last_seq = 0;
  bool in_watchdog = false;
  PortUpkeep upkeep;
  upkeep.retry_ns = 500'000'000;  // a bring-up uploads firmware: try less often
  upkeep.open_pump_us = 500;
  const std::function<bool()> reconnect = [this] {
    try {
      bringUp();
    } catch (const DeviceError&) {
      return false;  // still absent or not ready: read() keeps reporting the disconnect
    }
    reconnects_.fetch_add(1, std::memory_order_relaxed);
    return true;
  };
  const std::function<void(bool)> changed = [this](bool up) {
    dev_snap_.connected = up;
    in_.publish(dev_snap_);
  };
  while (!stopping()) {
    const int64_t now = monotonicNs();
    if (!upkeep.keep(*port_, reconnect, changed)) continue;
    if (now - last_send < kSendPeriodNs) continue;
    Motors m;
    out_.read(m);
    if (m.seq != last_seq) {
      last_seq = m.seq;
      last_new = now;
      in_watchdog = false;
    }
    const bool stale = now - last_new > kWatchdogNs;
    if (stale && !in_watchdog && !m.safe) {
      watchdog_.fetch_add(1, std::memory_order_relaxed);
      in_watchdog = true;
    }
    falcon::Command c;
    if (!m.safe && !stale)
      for (int i = 0; i < 3; ++i) c.motor[i] = m.m[i];
    const bool homed = dev_snap_.report.homed == kAllHomed;
    c.homing = !homed;
    c.leds = !homed ? falcon::kLedRed : (m.safe || stale) ? falcon::kLedBlue : falcon::kLedGreen;
    falcon::encodeCommand(c, frame);
    if (port_->send(frame)) last_send = now;
  }
  if (port_->isOpen()) {  // leave the arms unpowered
    falcon::encodeCommand(falcon::Command{}, frame);
    PortUpkeep::sendFinal(*port_, frame);
  }
}

IoStatus FalconProbe::read(ProbeState& out, int64_t now_ns) noexcept {
  Snapshot s;
  in_.read(s);
  const IoStatus health = watch_.check(s.connected, s.frames, s.malformed, s.received_ns, now_ns);
  if (health == IoStatus::kDisconnected) pose_valid_ = false;
  if (health != IoStatus::kOk) return health;
  if (s.report.homed != kAllHomed) {
    pose_valid_ = false;
    return IoStatus::kDeviceFault;  // not homed yet: no position to trust, no force
  }
  if (!watch_.fresh(s.frames)) return IoStatus::kNoData;
  const glm::dvec3 theta = falcon::anglesFromEncoders(cfg_.geometry, s.report.encoder);
  glm::dvec3 p;
  if (!falcon::forward(cfg_.geometry, theta, p)) {
    pose_valid_ = false;
    return IoStatus::kMalformed;  // encoders no linkage can produce
  }
  const bool continuous = pose_valid_;
  theta_ = theta;
  pose_valid_ = true;
  return track_.fill(out, p, s.report.buttons, now_ns, continuous);
}

IoStatus FalconProbe::write(const ProbeCommand& cmd) noexcept {
  Motors m;
  m.seq = ++motor_seq_;
  glm::dvec3 tau(0.0);
  if (pose_valid_ &&
      falcon::torquesForForce(cfg_.geometry, theta_, track_.lastMm(), clampForce(cmd.force_n, caps_.max_force_n), tau)) {
    falcon::motorCommands(cfg_.geometry, tau, m.m);
    m.safe = false;
  }
  out_.publish(m);
  return IoStatus::kOk;
}

void FalconProbe::setSafe() noexcept {
  Motors m;
  m.seq = ++motor_seq_;
  out_.publish(m);
}

}  // namespace microsim
