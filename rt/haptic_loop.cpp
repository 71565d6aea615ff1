#include "rt/haptic_loop.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <stdexcept>

#include "rt/alloc_count.h"
#include "rt/tick_metrics.h"
#include "rt/tool_display.h"
#include "scene/fluid/field_config.h"

namespace microsim {

HapticLoop::HapticLoop(Probe& probe, Llo& llo, const TissueTable& tissues, SceneBuffer& buffer, HapticConfig cfg)
    : probe_(probe),
      llo_(llo),
      tissues_(tissues),
      buffer_(buffer),
      cfg_(cfg),
      contact_(llo, tissues, ContactParams{probe.capabilities().max_stiffness_n_per_mm}),
      material_(llo, cfg.worn_bricks),
      blackbox_(cfg.blackbox_ticks) {
  cfg_.tools = std::clamp(cfg_.tools, 1, kMaxTrayTools);
  contact_.useMaterial(&material_);
  takeUp(0);
}

glm::dvec3 HapticLoop::toolAxis() const noexcept {
  // A device that reports its orientation holds the shaft along its own +z; one that
  // reports none (the identity) holds it up the microscope's axis.
  const glm::dquat& q = state_.orientation;
  if (have_state_ && std::abs(std::abs(q.w) - 1.0) > 1e-9 && std::isfinite(q.w + q.x + q.y + q.z))
    return glm::normalize(q * glm::dvec3(0.0, 0.0, 1.0));
  return cfg_.tool_axis;
}

void HapticLoop::takeUp(uint8_t tool) noexcept {
  tool_in_hand_ = tool;
  const InstrumentSpec& s = instrument(tool);
  contact_.setShape(ContactShape{s.tip_radius_mm, s.shaft_radius_mm, s.shaft_length_mm});
  motor_.reset();
  grasp_.release();
  // A new instrument may start inside tissue: the contact finds out, with zero force.
  if (have_state_) contact_.reset(state_.position_mm, toolAxis());
}

HapticLoop::~HapticLoop() { stop(); }

void HapticLoop::connect(const HapticSinks& sinks) {
  if (thread_.joinable() || stats_.ticks > 0) throw std::logic_error("the haptic loop's sinks are given before its first tick");
  sinks_ = sinks;
}

void HapticLoop::start() {
  if (thread_.joinable()) return;
  const int64_t now = monotonicNs();
  if (sinks_.session_start_ns == 0) sinks_.session_start_ns = now;  // the console's clock starts here
  if (sinks_.sound_start_ns == 0) sinks_.sound_start_ns = now;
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
    overruns_live_ = clock.overruns();
    tick(t.woke_ns, t.dt_ns, t.woke_ns - t.deadline_ns);
  }
  stats_.overruns = clock.overruns();
  stats_.usage = threadUsage() - usage_at_start;
  stats_.allocations_after_start = threadAllocations() - allocs_at_start;
  probe_.setSafe();
  running_.store(false, std::memory_order_release);
}

void HapticLoop::tick(int64_t now, int64_t dt_ns, int64_t period_error_ns) noexcept {
  TickInput in;
  in.now_ns = now;
  in.dt_ns = dt_ns;
  in.period_error_ns = period_error_ns;
  const int64_t io0 = monotonicNs();
  in.read_status = probe_.read(in.reading, now);
  const int64_t io_ns = monotonicNs() - io0;
  in.paused = paused_.load(std::memory_order_relaxed);
  in.cut_enabled = cut_enabled_.load(std::memory_order_relaxed);
  in.edit_room = buffer_.hasRoomFromHaptic();
  const uint8_t tool = tool_.load(std::memory_order_relaxed);
  in.tool = tool < cfg_.tools ? tool : 0;
  in.irrigate = irrigating_.load(std::memory_order_relaxed);
  // A reset waits for room to send its record, as a cut does.
  in.reset = sinks_.reset_from && in.edit_room && reset_requests_.load(std::memory_order_relaxed) != resets_done_;
  if (in.reset) resets_done_++;
  if (!sinks_.record) {
    step(in, io_ns, nullptr);
    return;
  }
  SessionTick rec;
  step(in, io_ns, &rec);
  if (!sinks_.record->tryPush(rec)) record_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void HapticLoop::reset(const TickInput& in) noexcept {
  llo_.restoreFrom(*sinks_.reset_from);
  material_.clear();
  // The removal counts go on: what was removed (and harmed) before a reset still counts.
  stats_.pool_full = false;
  CutRecord r;
  r.kind = CutRecord::kReset;
  r.tick = stats_.ticks;
  r.time_ns = in.now_ns;
  r.sequence = cut_sequence_++;
  if (buffer_.publishEditFromHaptic(r)) stats_.edits_made++;
  // The tool starts again from the device (never trapped: inside tissue, it is
  // embedded with zero force until it is out), and the force ramps back in.
  if (have_state_) contact_.reset(state_.position_mm, toolAxis());
  motor_.reset();
  grasp_.release();
  give_way_ticks_ = 0;
  falling_ = false;
  ease_k_ = 0.0;
  last_force_ = glm::dvec3(0.0);
  since_recovery_ = 0;
  resets_done_live_.fetch_add(1, std::memory_order_relaxed);
}

void HapticLoop::publishLive(const TickOutcome& t) noexcept {
  if (!sinks_.live || stats_.ticks % uint64_t(std::max(1, sinks_.live_every_ticks)) != 0) return;
  LiveCounters n;
  n.ticks = stats_.ticks;
  n.overruns = overruns_live_;
  for (uint64_t e : stats_.fault_episodes) n.fault_episodes += e;
  n.edits = stats_.edits_made;
  n.resets = resets_done_live_.load(std::memory_order_relaxed);
  n.drill_rpm = motor_.rpm(instrument(t.tool));
  n.stalled = motor_.stalled();
  LiveSnapshot s = liveSnapshotOf(t, n);
  if (sinks_.metrics) s.metrics = sinks_.metrics->total();
  (void)sinks_.live->tryPush(s);
}

void HapticLoop::step(const TickInput& in, int64_t io_ns, SessionTick* out) noexcept {
  const int64_t now = in.now_ns;
  TickOutcome t;
  t.in = &in;
  t.tick = stats_.ticks;
  t.session_ns = now - sinks_.session_start_ns;
  t.period_error_ns = int32_t(std::clamp<int64_t>(in.period_error_ns, INT32_MIN, INT32_MAX));
  t.io_status = applyReading(in);
  t.fault_began = updateSafety(t.io_status, in.paused);
  if (in.reset && sinks_.reset_from) reset(in);  // before contact: the tool meets the restored scene
  if (in.tool != tool_in_hand_) takeUp(in.tool);

  ContactResult c;
  bool switch_on = false;
  if (have_state_ && !safe_ && !clutched_) {
    c = contact_.update(state_.position_mm, state_.velocity_mm_s, toolAxis());
    last_proxy_mm_ = c.proxy_mm;
    if (c.gave_way) give_way_ticks_ = 50;  // soft tissue yielded: the force eases off
    switch_on = (state_.buttons & kButtonCut) && in.cut_enabled;
    t.contact_force_scene_n = shapeForce(c, in, switch_on);
    const double ramp = std::min(1.0, double(++since_recovery_) / double(std::max(1, cfg_.force_ramp_ticks)));
    t.contact_force_scene_n *= ramp;
    t.force_scene_n = clampForce(t.contact_force_scene_n, probe_.capabilities().max_force_n);
    t.cutting = switch_on && !stats_.pool_full;
    if (t.cutting) t.cut_sent = cut(c, in, t.cut);
    if (give_way_ticks_ > 0) give_way_ticks_--;
    if (t.cut_sent) give_way_ticks_ = 50;
  } else {
    motor_.step(instrument(in.tool), false, 0.0, double(in.dt_ns) * 1e-9);
    grasp_.release();
    last_force_ = glm::dvec3(0.0);
    ease_k_ = 0.0;
  }
  const glm::dvec3& force = t.force_scene_n;
  // What the device did to the environment this tick: -F . v dt [N mm = mJ].
  stats_.passivity_j -= glm::dot(force, state_.velocity_mm_s) * double(in.dt_ns) * 1e-12;
  stats_.passivity_min_j = std::min(stats_.passivity_min_j, stats_.passivity_j);
  const int64_t w0 = monotonicNs();
  const IoStatus wst = safe_ ? IoStatus::kOk : probe_.write(ProbeCommand{force});
  if (wst != IoStatus::kOk) probe_.setSafe();
  io_ns += monotonicNs() - w0;
  stats_.io_us.add(double(io_ns) * 1e-3);

  fillOutcome(t, c);
  buffer_.publishToolFromHaptic(toolStateOf(t));
  const int64_t end = monotonicNs();
  stats_.work_us.add(double(end - now) * 1e-3);
  t.work_ns = int32_t(std::clamp<int64_t>(end - now, 0, INT32_MAX));

  blackbox_.record(blackBoxRecordOf(t));
  // After recording, so that the dump ends with this tick: the start of a fault keeps
  // the ticks that led to it; a request (key, SIGUSR1) the ticks up to now.
  if (t.fault_began) blackbox_.freezeFromHaptic(FreezeReason::kDeviceFault);
  blackbox_.pollRequest();
  if (sinks_.metrics) sinks_.metrics->add(metricSampleOf(t), stats_.removed);
  if (out) *out = sessionTickOf(t);
  if (cfg_.field_step_ticks > 0 && stats_.ticks % uint64_t(cfg_.field_step_ticks) == 0) sendFieldStep(in, switch_on);
  publishLive(t);
  if (sinks_.sound) publishSound(force, c, in, switch_on);
  stats_.ticks++;
  ticks_live_.store(stats_.ticks, std::memory_order_relaxed);
}

// The tool drawn and the tick's state, once the force is written.
void HapticLoop::fillOutcome(TickOutcome& t, const ContactResult& c) const noexcept {
  // The tool drawn: the proxy on the surface; where it stopped while the clutch is
  // held; the device itself before the first report or in the safe state.
  t.tool_scene_mm = clutched_ ? last_proxy_mm_ : (!have_state_ || safe_) ? state_.position_mm : c.proxy_mm;
  // Its shaft: the contact's, held off bone where the device's axis turned into it.
  t.axis_scene = (!have_state_ || safe_ || clutched_) ? toolAxis() : c.proxy_axis;
  t.device_scene_mm = state_.position_mm;
  t.device_has_force = probe_.capabilities().has_force();
  t.buttons = state_.buttons;
  t.safe = safe_;
  t.in_fault = in_fault_;
  t.clutch = clutched_;
  t.paused = t.in->paused;
  t.in_contact = c.in_contact;
  t.cut_button = have_state_ && (state_.buttons & kButtonCut);
  t.pool_full = stats_.pool_full;
  t.tissue = c.in_contact ? c.label : 0;
  t.last_fault = last_fault_;
  t.tool = t.in->tool;
}

void HapticLoop::publishSound(const glm::dvec3& force, const ContactResult& c, const TickInput& in, bool switch_on) noexcept {
  const InstrumentSpec& spec = instrument(in.tool);
  SoundParams p;
  p.time_ns = in.now_ns - sinks_.sound_start_ns;
  p.wall_ns = monotonicNs();
  p.drill_speed = motor_.speed();
  p.drill_rot_hz = spec.rpm / 60.0;
  const double pressure = c.in_contact ? glm::length(force) : 0.0;
  p.drill_load = spec.stall_force_n > 0.0 ? std::min(1.0, pressure / spec.stall_force_n) : 0.0;
  p.cutting = switch_on && c.in_contact && spec.law == InstrumentLaw::kAbrasive;
  // Archard's hardness on a log scale: CSF's 0.01 N/mm² is 0, bone's 300 is 1.
  const double h = c.in_contact ? tissues_[c.label].hardness_n_per_mm2 : 0.0;
  p.cut_hardness = h > 0.0 ? std::clamp(std::log10(h / 0.01) / std::log10(300.0 / 0.01), 0.0, 1.0) : 0.0;
  p.aspirator_on = switch_on && spec.law == InstrumentLaw::kAspirate;
  p.occlusion = p.aspirator_on && c.in_contact ? 1.0 : 0.0;
  if (double f; sinks_.sound_fluid && sinks_.sound_fluid->read(f)) fluid_last_ = f;
  p.fluid = p.aspirator_on ? fluid_last_ : 0.0;
  const double limit = c.in_contact ? tissues_[c.label].force_limit_n : 0.0;
  p.over_limit = limit > 0.0 && glm::length(force) > limit;
  sinks_.sound->publish(p);
}

IoStatus HapticLoop::applyReading(const TickInput& in) noexcept {
  IoStatus st = in.read_status;
  if (st == IoStatus::kNoData) {
    if (++no_data_ticks_ > cfg_.no_data_timeout_ticks) st = IoStatus::kTimeout;
  } else {
    no_data_ticks_ = 0;
  }
  if (st != IoStatus::kOk) return st;
  ProbeState s = in.reading;
  s.position_mm = s.position_mm * cfg_.device_scale + cfg_.device_offset_mm + clutch_offset_mm_;
  s.velocity_mm_s *= cfg_.device_scale;
  const bool first = !have_state_;
  if (first && cfg_.has_start_tool) {
    clutch_offset_mm_ += cfg_.start_tool_mm - s.position_mm;
    s.position_mm = cfg_.start_tool_mm;
  }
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
  if (first) contact_.reset(state_.position_mm, toolAxis());
  return st;
}

bool HapticLoop::updateSafety(IoStatus st, bool paused) noexcept {
  const bool fault = st == IoStatus::kDisconnected || st == IoStatus::kTimeout || st == IoStatus::kMalformed ||
                     st == IoStatus::kDeviceFault;
  bool began = false;
  if (fault) {
    // Safe state first, within this tick; then count and report.
    probe_.setSafe();
    began = !in_fault_;
    if (began) stats_.fault_episodes[size_t(st)]++;
    in_fault_ = true;
    stats_.fault_ticks[size_t(st)]++;
    safe_ = true;
    last_fault_ = uint8_t(st);
    return began;
  }
  if (st == IoStatus::kOk) in_fault_ = false;
  if (paused) {
    probe_.setSafe();
    safe_ = true;
    return false;
  }
  if (st == IoStatus::kOk && safe_) {
    safe_ = false;
    since_recovery_ = 0;  // the force ramps back in
  }
  return false;
}

glm::dvec3 HapticLoop::shapeForce(const ContactResult& c, const TickInput& in, bool switch_on) noexcept {
  const InstrumentSpec& spec = instrument(in.tool);
  const double dt = double(in.dt_ns) * 1e-9;
  const double max_f = probe_.capabilities().max_force_n;
  // The burr's pressure: what the hand can press with through this device.
  const double press = probe_.capabilities().has_force() ? std::min(c.normal_force_n, max_f) : c.normal_force_n;
  motor_.step(spec, switch_on && spec.law == InstrumentLaw::kAbrasive, c.tip_contact ? press : 0.0, dt);
  glm::dvec3 f = c.force_n;
  if (spec.grasp_slip_n > 0.0) {
    // Forceps: the pedal closes the tines on the soft tissue the tip touches.
    const TissueProps& t = tissues_[c.label];
    const bool soft = c.tip_contact && !c.embedded && !t.rigid;
    const bool was_held = grasp_.held();
    const double k = std::min(t.stiffness_n_per_mm, probe_.capabilities().max_stiffness_n_per_mm);
    f += grasp_.step(switch_on, soft, k, spec.grasp_slip_n, c.proxy_mm);
    if (was_held && !grasp_.held()) give_way_ticks_ = 50;  // let go: the pull eases off at the give-way rate
  }
  // Tissue giving way under the tool (pierced, cut through or sucked away): the contact's
  // force falls no faster than the configured rate (the vibration rides on it,
  // unlimited), but never above what the contact it left would push with where the
  // hand is now: its stiffness times how far the device still is behind that contact's
  // plane. A tool broken through bone with the hand still pressing eases off; a tool
  // drawn back out of where the contact was feels it fade as it goes, and nothing in
  // free air (a force there would push the hand).
  const double prev = glm::length(last_force_), now = glm::length(f);
  double floor_n = prev - cfg_.force_fall_n_per_s * dt;
  if (spec.grasp_slip_n <= 0.0 && ease_k_ > 0.0)
    floor_n = std::min(floor_n, ease_k_ * std::max(0.0, glm::dot(ease_point_ - state_.position_mm, ease_normal_)));
  // Only what can give way eases: soft tissue, or bone under a drill; an aspirator
  // (its tip or its shaft) slipping off a bone ledge lets go at once.
  const bool law_cuts_bone = spec.law == InstrumentLaw::kAbrasive || spec.law == InstrumentLaw::kAblate;
  if (ease_rigid_ && !law_cuts_bone) floor_n = 0.0;
  // Once it has begun, the ramp down goes on until the contact's own force catches up.
  falling_ = (give_way_ticks_ > 0 || falling_) && now < floor_n && floor_n > 0.0;
  if (falling_) {
    f = (now > 1e-9 ? f / now : last_force_ / prev) * floor_n;
  } else if (c.in_contact && c.penetration_mm > 1e-3) {
    ease_point_ = c.proxy_mm;  // the contact the force would ease from
    ease_normal_ = c.normal;
    ease_k_ = glm::length(c.force_n) / c.penetration_mm;
    ease_rigid_ = c.shaft_contact || tissues_[c.label].rigid;  // the shaft touches bone alone
  }
  last_force_ = f;
  if (c.tip_contact && motor_.speed() > 0.0) f += motor_.vibrationN(spec, tissues_[c.label].vibration_n) * c.normal;
  return f;
}

bool HapticLoop::cut(const ContactResult& c, const TickInput& in, CutRecord& r) noexcept {
  const InstrumentSpec& spec = instrument(in.tool);
  // Only what the tip touches goes, and only by the instrument's law.
  if (spec.law == InstrumentLaw::kNone || !c.tip_contact || c.embedded) return false;
  const double dt = double(in.dt_ns) * 1e-9;
  const glm::dvec3 sp = llo_.meta().spacing_mm;
  double amount = 0.0;
  if (spec.law == InstrumentLaw::kAblate) {
    amount = 1.0;
  } else if (spec.law == InstrumentLaw::kAbrasive) {
    const double press = probe_.capabilities().has_force()
                             ? std::min(c.normal_force_n, probe_.capabilities().max_force_n)
                             : c.normal_force_n;
    // Archard: V = K F v dt / H; the record carries K F v dt in voxels (wear.h divides by H).
    amount = spec.wear_coefficient * press * motor_.surfaceSpeedMmS(spec) * dt / (sp.x * sp.y * sp.z);
  } else {
    amount = spec.suction * dt;
  }
  if (!(amount > 0.0)) return false;
  if (!in.edit_room) {
    stats_.cuts_paused_ring_full++;  // never cut what cannot be sent
    return false;
  }
  r.tick = stats_.ticks;
  r.time_ns = in.now_ns;
  const bool ablate = spec.law == InstrumentLaw::kAblate;
  // Ablation takes the tip's sphere where the hand holds it; a law wears the layer under
  // a tip resting on the surface, one voxel past its radius.
  const glm::dvec3 at = ablate ? state_.position_mm : c.proxy_mm;
  for (int a = 0; a < 3; ++a) r.centre_mm[a] = float(at[a]);
  r.radius_mm = float(spec.tip_radius_mm + (ablate ? 0.0 : std::max(sp.x, std::max(sp.y, sp.z))));
  r.dt_s = float(dt);
  r.amount = float(amount);
  r.law = ablate ? CutRecord::kRemoveAll : spec.law == InstrumentLaw::kAbrasive ? CutRecord::kAbrasive : CutRecord::kAspirate;
  r.tool = in.tool;
  const uint64_t touched = stats_.removed.voxels_touched;
  const EditStatus es = applyCut(llo_, &material_, tissues_, r, stats_.removed);
  if (es == EditStatus::kNodePoolFull || es == EditStatus::kBrickPoolFull) {
    stats_.pool_full = true;
    stats_.edits_pool_full++;
    edits_lost_live_.fetch_add(1, std::memory_order_relaxed);
  }
  // An ablator in contact sends its sphere every tick, as a laser fires (the hole it
  // sits in may already be empty); a law sends only what changed something.
  if (!ablate && stats_.removed.voxels_touched == touched) return false;
  r.sequence = cut_sequence_++;
  if (buffer_.publishEditFromHaptic(r)) {
    stats_.edits_made++;
  } else {
    stats_.edits_unsent++;  // counted lost by the render side, as the gap in the sequence
  }
  return true;
}

void HapticLoop::sendFieldStep(const TickInput& in, bool switch_on) noexcept {
  // Skipped, as a cut is, where the rings had no room as the tick began (the same on a
  // replay); paused, the field stands still too.
  if (!in.edit_room || in.paused) return;
  CutRecord r;
  r.kind = CutRecord::kField;
  r.tick = stats_.ticks;
  r.time_ns = in.now_ns;
  for (int a = 0; a < 3; ++a) r.centre_mm[a] = float(last_proxy_mm_[a]);
  r.radius_mm = float(instrument(in.tool).tip_radius_mm);
  r.dt_s = float(double(cfg_.field_step_ticks) * double(cfg_.period_ns) * 1e-9);
  r.tool = in.tool;
  const bool irrigate = in.irrigate || (have_state_ && (state_.buttons & kButtonIrrigate));
  r.law = uint8_t((switch_on && !safe_ && !clutched_ ? kFieldSwitchOn : 0) | (irrigate ? kFieldIrrigate : 0));
  r.sequence = cut_sequence_;
  (void)buffer_.publishFieldFromHaptic(r);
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
