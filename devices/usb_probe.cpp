#include "devices/usb_probe.h"

#include "devices/device_thread.h"

#include <chrono>

#include "devices/port_upkeep.h"
#include "devices/usb_link.h"

namespace microsim {

UsbProbe::UsbProbe(UsbProbeConfig cfg, std::unique_ptr<UsbPort> port)
    : cfg_(std::move(cfg)), port_(std::move(port)), watch_(cfg_.timeout_ms) {
  if (!port_) port_ = std::make_unique<UsbLink>(cfg_.vendor_id, cfg_.product_id, cfg_.interface_number);
  describe(cfg_.name, cfg_.workspace_min_mm, cfg_.workspace_max_mm, cfg_.force_output ? cfg_.max_force_n : 0.0,
           cfg_.max_stiffness_n_per_mm);
  track_.start(0.5 * (cfg_.workspace_min_mm + cfg_.workspace_max_mm));
}

UsbProbe::~UsbProbe() {
  stopDeviceThread();
  port_->close();
}

bool UsbProbe::connect(std::string& why) {
  UsbStreamSpec spec;
  spec.type = cfg_.transfer;
  spec.in_endpoint = cfg_.in_endpoint;
  spec.in_length = int(usbproto::kStateBytes);
  spec.in_flight = cfg_.in_flight;
  spec.out_endpoint = cfg_.out_endpoint;
  spec.out_length = cfg_.force_output ? int(usbproto::kForceBytes) : 0;
  if (!port_->open(why)) return false;
  decoder_.reset();
  if (!port_->startStream(spec, this)) {
    why = "cannot start the IN transfers of " + cfg_.name;
    port_->close();
    return false;
  }
  return true;
}

void UsbProbe::open() {
  std::string why;
  if (!connect(why)) throw DeviceError(cfg_.name + ": " + why);
  dev_snap_.connected = true;
  in_.publish(dev_snap_);
  startDeviceThread([this] { deviceThread(); });
}

void UsbProbe::onIn(std::span<const uint8_t> bytes, int64_t now_ns) noexcept {
  // Interrupt transfers carry one packet; a bulk transfer may carry several.
  bool any = false;
  do {
    usbproto::StatePacket p;
    const std::span<const uint8_t> one = bytes.first(std::min(bytes.size(), usbproto::kStateBytes));
    const uint64_t lost_before = decoder_.counters().lost;
    if (decoder_.decode(one, p) == IoStatus::kOk) {
      dev_snap_.state = p;
      dev_snap_.received_ns = now_ns;
      ++dev_snap_.valid;
      packets_.fetch_add(1, std::memory_order_relaxed);
      for (int a = 0; a < 3; ++a) last_um_[a].store(p.position_um[a], std::memory_order_relaxed);
      lost_.fetch_add(decoder_.counters().lost - lost_before, std::memory_order_relaxed);
    } else {
      ++dev_snap_.rejected;
      rejected_.fetch_add(1, std::memory_order_relaxed);
    }
    any = true;
    bytes = bytes.subspan(one.size());
  } while (!bytes.empty());
  if (any) in_.publish(dev_snap_);
}

void UsbProbe::deviceThread() {
  std::array<uint8_t, usbproto::kForceBytes> pkt{};
  uint64_t sent_seq = 0;
  uint8_t wire_seq = 0;
  PortUpkeep upkeep;
  upkeep.retry_ns = 200'000'000;
  upkeep.closed_pump_us = 10000;  // hotplug events arrive here
  upkeep.open_pump_us = 1000;
  upkeep.last_try_ns = monotonicNs();
  const std::function<bool()> reconnect = [this] {
    std::string why;
    if (!connect(why)) return false;
    reconnects_.fetch_add(1, std::memory_order_relaxed);
    return true;
  };
  const std::function<void(bool)> changed = [this](bool up) {
    dev_snap_.connected = up;
    in_.publish(dev_snap_);
  };
  while (!stopping()) {
    if (!upkeep.keep(*port_, reconnect, changed)) continue;
    Force f;
    out_.read(f);
    if (cfg_.force_output && f.seq != sent_seq) {
      usbproto::encodeForce(wire_seq, glm::dvec3(f.f[0], f.f[1], f.f[2]), f.enable, pkt);
      if (port_->send(pkt)) {
        sent_seq = f.seq;
        ++wire_seq;
      }
    }
  }
  // Leave the device commanded to zero force, not to its last value.
  if (port_->isOpen() && cfg_.force_output) {
    usbproto::encodeForce(wire_seq, glm::dvec3(0.0), false, pkt);
    PortUpkeep::sendFinal(*port_, pkt);
  }
}

IoStatus UsbProbe::read(ProbeState& out, int64_t now_ns) noexcept {
  Snapshot s;
  in_.read(s);
  const IoStatus health = watch_.check(s.connected, s.valid, s.rejected, s.received_ns, now_ns);
  if (health != IoStatus::kOk) return health;
  if (s.state.status & 1u) return IoStatus::kDeviceFault;
  if (!watch_.fresh(s.valid)) return IoStatus::kNoData;
  const glm::dvec3 p(s.state.position_um[0] * 1e-3, s.state.position_um[1] * 1e-3, s.state.position_um[2] * 1e-3);
  return track_.fill(out, p, s.state.buttons, now_ns);
}

IoStatus UsbProbe::write(const ProbeCommand& cmd) noexcept {
  if (!cfg_.force_output) return IoStatus::kOk;
  Force f;
  const glm::dvec3 c = clampForce(cmd.force_n, caps_.max_force_n);
  for (int a = 0; a < 3; ++a) f.f[a] = c[a];
  f.enable = true;
  f.seq = ++force_seq_;
  out_.publish(f);
  return IoStatus::kOk;
}

void UsbProbe::setSafe() noexcept {
  Force f;
  f.enable = false;
  f.seq = ++force_seq_;
  out_.publish(f);
}

}  // namespace microsim
