#include "devices/hid_probe.h"

#include "devices/device_thread.h"

#include <hidapi/hidapi.h>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include <chrono>
#include <cmath>
#include <cwchar>

#include "devices/clock.h"

namespace microsim {
namespace {

std::string narrow(const wchar_t* w) {
  std::string s;
  if (!w) return s;
  for (; *w; ++w) s.push_back(*w < 128 ? char(*w) : '?');
  return s;
}

}  // namespace

std::vector<HidDeviceInfo> listHidDevices() {
  std::vector<HidDeviceInfo> out;
  if (hid_init() != 0) return out;
  hid_device_info* all = hid_enumerate(0, 0);
  for (hid_device_info* d = all; d; d = d->next) {
    HidDeviceInfo i;
    i.path = d->path ? d->path : "";
    i.vendor_id = d->vendor_id;
    i.product_id = d->product_id;
    i.usage_page = d->usage_page;
    i.usage = d->usage;
    i.interface_number = d->interface_number;
    i.manufacturer = narrow(d->manufacturer_string);
    i.product = narrow(d->product_string);
    out.push_back(i);
  }
  hid_free_enumeration(all);
  return out;
}

HidProbe::HidProbe(HidMap map, std::string path)
    : map_(std::move(map)), path_(std::move(path)), watch_(map_.timeout_ms) {
  describe(map_.name.empty() ? "HID probe" : map_.name, map_.workspace_min_mm, map_.workspace_max_mm,
           map_.has_output ? map_.max_force_n : 0.0, map_.max_stiffness_n_per_mm);
  position_ = 0.5 * (map_.workspace_min_mm + map_.workspace_max_mm);
}

HidProbe::~HidProbe() {
  stopDeviceThread();
  disconnect();
}

bool HidProbe::connect() {
  std::string path = by_match_ ? std::string() : path_;
  if (path.empty()) {
    for (const HidDeviceInfo& d : listHidDevices())
      if (map_.matches(d.vendor_id, d.product_id, d.usage_page, d.usage)) {
        path = d.path;
        break;
      }
    if (path.empty()) return false;
  }
  hid_device* h = hid_open_path(path.c_str());
  if (!h) return false;
  // hid_write() blocks on a device that stops taking output reports, which would
  // stall this thread (and its shutdown): output goes through a non-blocking node.
  if (map_.has_output) {
    out_fd_ = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (out_fd_ < 0) {
      hid_close(h);
      return false;
    }
  }
  dev_ = h;
  current_ = path;
  return true;
}

void HidProbe::disconnect() {
  if (dev_) hid_close(static_cast<hid_device*>(dev_));
  if (out_fd_ >= 0) ::close(out_fd_);
  dev_ = nullptr;
  out_fd_ = -1;
}

void HidProbe::open() {
  if (hid_init() != 0) throw DeviceError("hidapi: cannot initialise");
  by_match_ = path_.empty();
  if (!connect())
    throw DeviceError(path_.empty() ? "no HID device matches " + caps_.name + " (see `microsim devices`)"
                                    : "cannot open " + path_ + " (permissions? see docs/INTEGRATING.md)");
  if (by_match_) path_ = current_;
  Snapshot s;
  s.connected = true;
  in_.publish(s);
  startDeviceThread([this] { deviceThread(); });
}

void HidProbe::deviceThread() {
  std::vector<uint8_t> buf(size_t(std::max(map_.longestReport(), 1)) + 1);
  std::vector<uint8_t> outbuf(size_t(std::max(map_.output.length, 1)));
  Snapshot s;
  s.connected = true;
  Force f;
  uint64_t written = 0;
  auto last_check = std::chrono::steady_clock::now();
  while (!stopping()) {
    // Some transports (and emulators) keep a dead device's descriptor readable: its
    // sysfs entry or node vanishing is the other sign of an unplugged device.
    if (dev_ && std::chrono::steady_clock::now() - last_check > std::chrono::milliseconds(50)) {
      last_check = std::chrono::steady_clock::now();
      const std::string name = current_.substr(current_.find_last_of('/') + 1);
      if (::access(current_.c_str(), F_OK) != 0 || ::access(("/sys/class/hidraw/" + name).c_str(), F_OK) != 0) {
        disconnect();
        s.connected = false;
        in_.publish(s);
        continue;
      }
    }
    if (!dev_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (connect()) {
        reconnects_.fetch_add(1, std::memory_order_relaxed);
        s.connected = true;
        in_.publish(s);
      }
      continue;
    }
    auto* h = static_cast<hid_device*>(dev_);
    // One report per read: hidraw returns whole reports.
    const int n = hid_read_timeout(h, buf.data(), size_t(map_.longestReport()), 2);
    if (n < 0) {
      disconnect();
      s.connected = false;
      in_.publish(s);
      continue;
    }
    if (n > 0) {
      if (decodeHidReport(map_, std::span<const uint8_t>(buf.data(), size_t(n)), s.input) == IoStatus::kOk) {
        ++s.reports;
        s.received_ns = monotonicNs();
        reports_.fetch_add(1, std::memory_order_relaxed);
      } else {
        ++s.malformed;
        malformed_.fetch_add(1, std::memory_order_relaxed);
      }
      in_.publish(s);
    }
    if (map_.has_output && out_.read(f) && f.seq != written) {
      written = f.seq;
      const size_t len = encodeHidForce(map_, glm::dvec3(f.f[0], f.f[1], f.f[2]), outbuf);
      if (len > 0 && ::write(out_fd_, outbuf.data(), len) < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK) {
          dropped_.fetch_add(1, std::memory_order_relaxed);  // the next command supersedes it
        } else {
          disconnect();
          s.connected = false;
          in_.publish(s);
        }
      }
    }
  }
}

IoStatus HidProbe::read(ProbeState& out, int64_t now_ns) noexcept {
  Snapshot s;
  in_.read(s);
  const double dt = last_ns_ ? double(now_ns - last_ns_) * 1e-9 : 0.0;
  last_ns_ = now_ns;
  const bool streams = map_.timeout_ms > 0.0;
  if (streams) {
    // A streaming device that stays connected but stops reporting is caught here.
    const IoStatus health = watch_.check(s.connected, s.reports, s.malformed, s.received_ns, monotonicNs());
    if (health != IoStatus::kOk) return health;
  } else if (!s.connected) {
    return IoStatus::kDisconnected;
  }
  const bool bad = s.malformed != seen_malformed_;
  seen_malformed_ = s.malformed;
  const bool fresh = s.reports != seen_reports_;
  seen_reports_ = s.reports;
  last_ = s;
  const HidInput& in = s.input;
  glm::dvec3 v(in.axes[0], in.axes[1], in.axes[2]);
  if (map_.rate_mode) {
    // Axes are deflections in -1..1 (after scale): velocity, integrated every tick.
    out.velocity_mm_s = v * map_.rate_mm_s;
    position_ = glm::clamp(position_ + out.velocity_mm_s * dt, map_.workspace_min_mm, map_.workspace_max_mm);
  } else {
    const glm::dvec3 p = clamp_ ? glm::clamp(v, map_.workspace_min_mm, map_.workspace_max_mm) : v;
    if (fresh) {
      // The velocity from this report and the one before, over their arrival times,
      // through a first-order low-pass of 5 ms (a haptic driver's velocity filter).
      const int64_t gap = report_ns_ ? s.received_ns - report_ns_ : 0;
      if (gap > 0 && seq_ > 0) {
        const glm::dvec3 raw = (p - position_) / (double(gap) * 1e-9);
        const double a = 1.0 - std::exp(-double(gap) * 1e-9 / 0.005);
        velocity_ += a * (raw - velocity_);
        report_interval_ns_ = gap;
      }
      report_ns_ = s.received_ns;
      position_ = p;
    } else if (!streams && report_ns_ && monotonicNs() - report_ns_ > 2 * report_interval_ns_ + 5'000'000) {
      velocity_ = glm::dvec3(0.0);  // a device that reports on change has stopped moving
    }
    out.velocity_mm_s = velocity_;
  }
  out.position_mm = position_;
  out.buttons = in.buttons;
  if (streams && !fresh && !bad) return IoStatus::kNoData;  // nothing new: the loop holds the last state
  out.sequence = ++seq_;
  return bad ? IoStatus::kMalformed : IoStatus::kOk;
}

IoStatus HidProbe::write(const ProbeCommand& cmd) noexcept {
  if (!map_.has_output) return IoStatus::kOk;
  Force f;
  const glm::dvec3 c = clampForce(cmd.force_n, caps_.max_force_n);
  for (int a = 0; a < 3; ++a) f.f[a] = c[a];
  f.seq = ++force_seq_;
  out_.publish(f);
  return IoStatus::kOk;
}

void HidProbe::setSafe() noexcept { (void)write(ProbeCommand{}); }

}  // namespace microsim
