#include "rt/haptic_loop.h"

#include <algorithm>
#include <chrono>

#include "rt/alloc_count.h"

namespace microsim {

HapticLoop::HapticLoop(Probe& probe, Llo& llo, const TissueTable& tissues, SceneBuffer& buffer, HapticConfig cfg)
    : probe_(probe),
      llo_(llo),
      tissues_(tissues),
      buffer_(buffer),
      cfg_(cfg),
      contact_(llo, tissues, ContactParams{probe.capabilities().max_stiffness_n_per_mm}),
      blackbox_(cfg.blackbox_ticks) {}

HapticLoop::~HapticLoop() { stop(); }

void HapticLoop::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
  while (!running_.load(std::memory_order_acquire)) std::this_thread::yield();
}

void HapticLoop::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void HapticLoop::run() {
  stats_.realtime = applyRealtime(cfg_.realtime);
  prefaultStack();
  PeriodicClock clock(cfg_.period_ns, cfg_.spin_ns);
  const uint64_t allocs_at_start = threadAllocations();
  const ThreadUsage usage_at_start = threadUsage();
  running_.store(true, std::memory_order_release);
  clock.start(monotonicNs());
  while (!stop_.load(std::memory_order_acquire)) {
    const PeriodicClock::Tick t = clock.waitNext();
    stats_.period_error_us.add(double(t.woke_ns - t.deadline_ns) * 1e-3);
    stats_.late.count(t.deadline_ns, t.woke_ns, t.sleep_late_ns, t.max_spin_gap_ns);
    tick(t.woke_ns, t.dt_ns, t.woke_ns - t.deadline_ns);
  }
  stats_.overruns = clock.overruns();
  stats_.usage = threadUsage() - usage_at_start;
  stats_.allocations_after_start = threadAllocations() - allocs_at_start;
  probe_.setSafe();
  running_.store(false, std::memory_order_release);
}

void HapticLoop::tick(int64_t now, int64_t dt_ns, int64_t period_error_ns) noexcept {
  const int64_t io0 = monotonicNs();
  const IoStatus st = readProbe(now);
  int64_t io_ns = monotonicNs() - io0;
  const bool fault_began = updateSafety(st);

  ContactResult c;
  glm::dvec3 force(0.0);
  bool cutting = false;
  if (have_state_ && !safe_ && !clutched_) {
    c = contact_.update(state_.position_mm, state_.velocity_mm_s);
    last_proxy_mm_ = c.proxy_mm;
    const double ramp = std::min(1.0, double(++since_recovery_) / double(std::max(1, cfg_.force_ramp_ticks)));
    force = clampForce(c.force_n * ramp, probe_.capabilities().max_force_n);
    cutting = (state_.buttons & kButtonCut) && cut_enabled_.load(std::memory_order_relaxed) && !stats_.pool_full;
    if (cutting) cut(c, now, dt_ns);
  }
  const int64_t w0 = monotonicNs();
  const IoStatus wst = safe_ ? IoStatus::kOk : probe_.write(ProbeCommand{force});
  if (wst != IoStatus::kOk) probe_.setSafe();
  io_ns += monotonicNs() - w0;
  stats_.io_us.add(double(io_ns) * 1e-3);

  const ToolState ts = publishTool(c, force, now);
  const int64_t end = monotonicNs();
  stats_.work_us.add(double(end - now) * 1e-3);

  TickRecord rec;
  rec.tick = stats_.ticks;
  rec.time_ns = now;
  rec.period_error_ns = int32_t(std::clamp<int64_t>(period_error_ns, INT32_MIN, INT32_MAX));
  rec.work_ns = int32_t(std::min<int64_t>(end - now, INT32_MAX));
  for (int a = 0; a < 3; ++a) {
    rec.device_mm[a] = float(ts.device_mm[a]);
    rec.proxy_mm[a] = float(ts.proxy_mm[a]);
    rec.force_n[a] = float(force[a]);
  }
  rec.buttons = state_.buttons;
  rec.io_status = uint8_t(st);
  rec.safe = ts.safe;
  rec.cutting = cutting ? 1 : 0;
  blackbox_.record(rec);
  // After recording, so that the dump ends with this tick: the start of a fault keeps
  // the ticks that led to it; a request (key, SIGUSR1) the ticks up to now.
  if (fault_began) blackbox_.freezeFromHaptic(FreezeReason::kDeviceFault);
  blackbox_.pollRequest();
  stats_.ticks++;
  ticks_live_.store(stats_.ticks, std::memory_order_relaxed);
}

IoStatus HapticLoop::readProbe(int64_t now) noexcept {
  ProbeState s;
  IoStatus st = probe_.read(s, now);
  if (st == IoStatus::kNoData) {
    if (++no_data_ticks_ > cfg_.no_data_timeout_ticks) st = IoStatus::kTimeout;
  } else {
    no_data_ticks_ = 0;
  }
  if (st != IoStatus::kOk) return st;
  s.position_mm = s.position_mm * cfg_.device_scale + cfg_.device_offset_mm + clutch_offset_mm_;
  s.velocity_mm_s *= cfg_.device_scale;
  if (!have_state_) contact_.reset(s.position_mm);
  // Clutch: the device moves, the tool stays where it was when the clutch closed. The
  // device-to-scene offset follows the device, so that on release the tool goes on
  // from where it stopped rather than jumping to where the device now is.
  const bool clutch = (s.buttons & kButtonClutch) && have_state_;
  if (clutch) {
    if (!clutched_) clutch_anchor_mm_ = state_.position_mm;
    clutch_offset_mm_ += clutch_anchor_mm_ - s.position_mm;
    s.position_mm = clutch_anchor_mm_;
    s.velocity_mm_s = glm::dvec3(0.0);
  }
  clutched_ = clutch;
  state_ = s;
  have_state_ = true;
  return st;
}

bool HapticLoop::updateSafety(IoStatus st) noexcept {
  const bool fault = st == IoStatus::kDisconnected || st == IoStatus::kTimeout || st == IoStatus::kMalformed ||
                     st == IoStatus::kDeviceFault;
  if (fault) {
    // Safe state first, within this tick; then count and report.
    probe_.setSafe();
    const bool began = !in_fault_;
    if (began) stats_.fault_episodes[size_t(st)]++;
    in_fault_ = true;
    stats_.fault_ticks[size_t(st)]++;
    safe_ = true;
    last_fault_ = uint8_t(st);
    return began;
  }
  if (st == IoStatus::kOk) {
    in_fault_ = false;
    if (safe_) {
      safe_ = false;
      since_recovery_ = 0;  // the force ramps back in
    }
  }
  return false;
}

void HapticLoop::cut(const ContactResult& c, int64_t now, int64_t dt_ns) noexcept {
  if (!buffer_.hasRoomFromHaptic()) {
    stats_.cuts_paused_ring_full++;  // never cut what cannot be sent
    return;
  }
  CutRecord r;
  r.tick = stats_.ticks;
  r.time_ns = now;
  // The tool cuts where it presses: from the proxy (on the surface) up to one tool
  // radius towards the device (inside the tissue).
  const glm::dvec3 push = state_.position_mm - c.proxy_mm;
  const double depth = glm::length(push);
  const glm::dvec3 centre = depth > 1e-9 ? c.proxy_mm + push * (std::min(depth, cfg_.tool_radius_mm) / depth) : c.proxy_mm;
  for (int a = 0; a < 3; ++a) r.centre_mm[a] = float(centre[a]);
  r.radius_mm = float(cfg_.tool_radius_mm);
  r.dt_s = float(double(dt_ns) * 1e-9);
  const uint64_t touched = stats_.removed.voxels_touched;
  const EditStatus es = carveSphere(llo_, tissues_, r, stats_.removed);
  if (es == EditStatus::kNodePoolFull || es == EditStatus::kBrickPoolFull) stats_.pool_full = true;
  if (stats_.removed.voxels_touched != touched) {
    r.sequence = cut_sequence_++;
    if (buffer_.publishEditFromHaptic(r)) stats_.edits_made++;
  }
}

ToolState HapticLoop::publishTool(const ContactResult& c, const glm::dvec3& force, int64_t now) noexcept {
  ToolState ts;
  // The tool drawn: the proxy on the surface; where it stopped while the clutch is
  // held; the device itself before the first report or in the safe state.
  const glm::dvec3 tool = clutched_ ? last_proxy_mm_ : (!have_state_ || safe_) ? state_.position_mm : c.proxy_mm;
  for (int a = 0; a < 3; ++a) {
    ts.proxy_mm[a] = tool[a];
    ts.device_mm[a] = state_.position_mm[a];
    ts.force_n[a] = force[a];
  }
  ts.tick = stats_.ticks;
  ts.time_ns = now;
  ts.buttons = state_.buttons;
  ts.safe = safe_ ? 1 : 0;
  ts.fault = last_fault_;
  ts.pool_full = stats_.pool_full ? 1 : 0;
  ts.in_contact = c.in_contact ? 1 : 0;
  buffer_.publishToolFromHaptic(ts);
  return ts;
}

Histogram runBareLoop(double seconds, int64_t period_ns, int64_t spin_ns, const RealtimeSettings& rt,
                      BareLoopInfo* info, const std::function<void(double)>& on_progress) {
  Histogram h(20000);
  BareLoopInfo rep;
  std::atomic<bool> done{false};
  std::thread t([&] {
    rep.realtime = applyRealtime(rt);
    prefaultStack();
    PeriodicClock clock(period_ns, spin_ns);
    const ThreadUsage usage_at_start = threadUsage();
    const int64_t start = monotonicNs();
    clock.start(start);
    const int64_t end = start + int64_t(seconds * 1e9);
    for (;;) {
      const PeriodicClock::Tick k = clock.waitNext();
      if (k.woke_ns >= end) break;
      h.add(double(k.woke_ns - k.deadline_ns) * 1e-3);
      rep.late.count(k.deadline_ns, k.woke_ns, k.sleep_late_ns, k.max_spin_gap_ns);
    }
    rep.usage = threadUsage() - usage_at_start;
    done.store(true, std::memory_order_release);
  });
  // Progress only: the loop's end is its own deadline, and join() waits for it.
  const int64_t t0 = monotonicNs();
  while (on_progress && !done.load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    on_progress(double(monotonicNs() - t0) * 1e-9);
  }
  t.join();
  if (info) *info = rep;
  return h;
}

}  // namespace microsim
