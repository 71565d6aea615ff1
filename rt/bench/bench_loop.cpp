#include "rt/bench/bench_loop.h"

#include "rt/realtime.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace microsim::bench {

namespace {
constexpr int64_t kPeriodNs = 1000000;  // 1 kHz
constexpr int64_t kStallNs = 4 * kPeriodNs;  // a tick this long after the last: the host, not the device

bool isFault(IoStatus s) noexcept {
  return s == IoStatus::kDisconnected || s == IoStatus::kTimeout || s == IoStatus::kDeviceFault;
}
}  // namespace

namespace {
double peakToPeak(const std::vector<Sample>& s, size_t from, size_t to, int axis) noexcept {
  double lo = 1e300, hi = -1e300;
  for (size_t i = from; i < to; ++i) {
    lo = std::min(lo, s[i].position_mm[axis]);
    hi = std::max(hi, s[i].position_mm[axis]);
  }
  return to > from ? hi - lo : 0.0;
}
}  // namespace

bool oscillating(const std::vector<Sample>& s, size_t first, size_t end, int axis, double threshold_mm) noexcept {
  if (end <= first + 8) return false;
  const size_t q = (end - first) / 4;
  const double second = peakToPeak(s, first + q, first + 2 * q, axis), third = peakToPeak(s, first + 2 * q, first + 3 * q, axis),
               last = peakToPeak(s, end - q, end, axis);
  // Moving in both of the last two quarters, not dying away between them, and growing
  // since the second (a wall near its limit rings down slowly, but it rings down).
  const bool sustained = third > threshold_mm && last > threshold_mm && last >= 0.9 * third && last > second;
  return sustained || last > 50.0 * threshold_mm;
}

BenchLoop::BenchLoop(Probe& probe, Integrator* hand, double cap_n, ClockSource& clock, bool realtime)
    : probe_(probe), hand_(hand), cap_n_(cap_n), clock_(clock), realtime_(realtime) {}

glm::dvec3 BenchLoop::force(const ForceLaw& law, const ProbeState& s, double tp) noexcept {
  switch (law.kind) {
    case ForceLaw::kNone: return glm::dvec3(0.0);
    case ForceLaw::kConstant: return law.force_n;
    case ForceLaw::kSpring: return -law.k_n_per_mm * (s.position_mm - law.centre_mm) - law.damping_n_s_per_mm * velocity_;
    case ForceLaw::kWall: {
      const double pen = law.side * (s.position_mm[law.axis] - law.centre_mm[law.axis]);
      glm::dvec3 f(0.0);
      if (pen > 0.0) f[law.axis] = -law.side * law.k_n_per_mm * pen;
      if (tp < law.tap_s) f[law.axis] += law.side * law.tap_n;
      return f;
    }
  }
  return glm::dvec3(0.0);
}

StepRun BenchLoop::run(const std::vector<Phase>& phases, const std::atomic<bool>& stop,
                       const std::function<void(const Sample&)>& live, const std::function<void()>& idle) {
  StepRun r;
  r.phases = phases;
  double total = 0.0;
  double longest_rung = 0.0;
  for (const Phase& p : phases) {
    total += p.seconds;
    if (p.stop_if_oscillating) longest_rung = std::max(longest_rung, p.seconds);
  }
  total += (kMaxRungReruns + kMaxRungConfirmations) * longest_rung;
  r.samples.reserve(size_t(total * 1000.0 * 1.05) + 1000);
  done_ = false;
  std::thread t([&] { loop(r, stop); });
  auto next_live = std::chrono::steady_clock::now();
  while (!done_.load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(idle ? 4 : 20));
    if (idle) idle();
    Sample s;
    if (live && std::chrono::steady_clock::now() >= next_live && latest_.read(s)) {
      live(s);
      next_live = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    }
  }
  t.join();
  return r;
}

void BenchLoop::loop(StepRun& r, const std::atomic<bool>& stop) noexcept {
  if (realtime_) (void)applyRealtime(RealtimeSettings{.enable = true, .lock_memory = false});
  prefaultStack();
  PeriodicClock clock(kPeriodNs, 0, clock_);
  const int64_t start = clock_.now();
  clock.start(start);
  ProbeState state;
  uint64_t last_seq = ~uint64_t(0);
  int64_t last_fresh_ns = -1;  // this loop's own record of the stream, for its gaps
  double usual_gap_ns = double(kPeriodNs);  // the stream's running interval (a 125 Hz HID device reports every 8 ms)
  const ProbeCapabilities& caps = probe_.capabilities();
  const double cap = std::min(cap_n_, caps.max_force_n);
  double phase_start = 0.0;
  size_t phase_first = 0;
  bool confirming = false;  // the next run of this rung is the one that confirms an oscillation
  for (size_t p = 0; p < r.phases.size(); ++p) {
    const Phase& ph = r.phases[p];
    bool faulted = false;    // a fault's zeroed force jolts the handle: that rung is not judged
    bool disturbed = false;  // the host stalled the loop or the device's stream: the force was held that long
    for (;;) {
      const PeriodicClock::Tick tk = clock.waitNext();
      r.skipped_deadlines += tk.skipped;
      if (tk.dt_ns > kStallNs) disturbed = true;
      const double t = double(tk.woke_ns - start) * 1e-9;
      const double tp = t - phase_start;
      if (tp >= ph.seconds || stop.load(std::memory_order_relaxed)) break;
      if (hand_) hand_->act(ph.hand, tp, ph.seconds, tk.woke_ns);
      const IoStatus st = probe_.read(state, tk.woke_ns);
      const bool fresh = st == IoStatus::kOk && state.sequence != last_seq;
      if (fresh) {
        // A reading four times the stream's usual interval (and over 4 ms) after the
        // last: the device thread was held off the CPU (on an emulated device, the
        // emulator's side too), and the force went unrefreshed at the grip however
        // steadily this loop ran.
        if (last_fresh_ns >= 0) {
          const double gap = double(tk.woke_ns - last_fresh_ns);
          if (gap > std::max(double(kStallNs), 4.0 * usual_gap_ns)) disturbed = true;
          usual_gap_ns += 0.02 * (std::min(gap, 4.0 * usual_gap_ns) - usual_gap_ns);
        }
        last_fresh_ns = tk.woke_ns;
        if (last_fresh_ns_ >= 0 && tk.woke_ns > last_fresh_ns_) {
          const glm::dvec3 v = (state.position_mm - last_pos_) / (double(tk.woke_ns - last_fresh_ns_) * 1e-9);
          velocity_ += 0.2 * (v - velocity_);  // a light low-pass over the finite difference
        }
        last_pos_ = state.position_mm;
        last_fresh_ns_ = tk.woke_ns;
        last_seq = state.sequence;
      }
      glm::dvec3 f(0.0);
      const bool outside = glm::any(glm::lessThan(state.position_mm, caps.workspace_min_mm - kWorkspaceMarginMm)) ||
                           glm::any(glm::greaterThan(state.position_mm, caps.workspace_max_mm + kWorkspaceMarginMm));
      if (isFault(st)) {
        faulted = true;
        probe_.setSafe();
      } else {
        if (!outside && cap > 0.0) f = clampForce(force(ph.law, state, tp), cap);
        (void)probe_.write(ProbeCommand{f});
      }
      Sample s;
      s.t_s = float(t);
      s.phase = uint16_t(p);
      s.status = st;
      s.fresh = fresh;
      s.buttons = state.buttons;
      s.position_mm = state.position_mm;
      s.force_n = f;
      s.now_ns = tk.woke_ns;
      if (r.samples.size() < r.samples.capacity()) r.samples.push_back(s);
      latest_.publish(s);
    }
    phase_start += ph.seconds;
    if (stop.load(std::memory_order_relaxed)) {
      r.interrupted = true;
      break;
    }
    if (ph.stop_if_oscillating && !faulted &&
        oscillating(r.samples, phase_first, r.samples.size(), ph.law.axis, ph.oscillation_mm)) {
      const bool rerun = disturbed && r.rerun_rungs < kMaxRungReruns;  // judge the device, not the host
      const bool confirm = !rerun && !confirming && r.confirmed_rungs < kMaxRungConfirmations;
      if (rerun || confirm) {
        if (rerun) ++r.rerun_rungs;
        if (confirm) ++r.confirmed_rungs;
        confirming = confirm;
        phase_first = r.samples.size();
        --p;
        continue;
      }
      r.stopped_at_phase = int(p);
      break;
    }
    confirming = false;
    phase_first = r.samples.size();
  }
  probe_.setSafe();
  done_.store(true, std::memory_order_release);
}

}  // namespace microsim::bench
