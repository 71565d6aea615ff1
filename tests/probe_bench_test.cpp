// The integrator's bench (rt/bench/): its steps against the simulated probe in stepped
// time (deterministic, and faster than real time), wrong calibrations caught and named,
// the stability step against the sampled-data wall's published limit, the safety paths,
// the calibrated config, and the calibration block itself.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "devices/calibration.h"
#include "devices/hid_map.h"
#include "devices/sim_probe.h"
#include "devices/usb_config.h"
#include "rt/bench/probe_bench.h"
#include "scene/error.h"
#include "tests/test_support.h"

namespace microsim::bench {
namespace {

// Time the loop steps itself: every sleep wakes exactly at its deadline.
class SteppedClock final : public ClockSource {
 public:
  int64_t now() noexcept override { return t_.load(); }
  void sleepUntil(int64_t until) noexcept override {
    if (until > t_.load()) t_.store(until);
  }

 private:
  std::atomic<int64_t> t_{1'000'000'000};
};

BenchSettings quick() {
  BenchSettings s;
  s.scripted = true;
  s.reports_s = 1.0;
  s.axis_s = 2.0;
  s.workspace_s = 3.0;
  s.force_axis_s = 2.0;
  s.force_scale_s = 3.0;
  s.rung_s = 0.6;
  return s;
}

struct SimBench {
  ProbeScript script;
  std::unique_ptr<SimProbe> sim;
  std::unique_ptr<Probe> probe;  // sim, perhaps calibrated
  std::unique_ptr<SimIntegrator> hand;
  SteppedClock clock;
  std::atomic<bool> stop{false};
  BenchContext c;
  explicit SimBench(const ProbeCalibration& cal = {}, BenchSettings s = quick()) {
    script.hand.on = true;
    auto p = std::make_unique<SimProbe>(script);
    hand = std::make_unique<SimIntegrator>(*p, glm::dvec3(-60.0), glm::dvec3(60.0), script.hand.damping_n_s_per_mm);
    sim = nullptr;
    raw = p.get();
    probe = withCalibration(std::move(p), cal);
    probe->open();
    c.settings = s;
    c.backend = "sim";
  }
  SimProbe* raw = nullptr;
  BenchReport run() { return runBench(*probe, hand.get(), c, {}, stop, clock); }
};

const StepResult* step(const BenchReport& r, const std::string& name) {
  for (const StepResult& s : r.steps)
    if (s.name == name) return &s;
  return nullptr;
}

bool mentions(const StepResult* s, const std::string& text) {
  if (!s) return false;
  for (const std::string& f : s->failures)
    if (f.find(text) != std::string::npos) return true;
  return false;
}

TEST(ProbeBench, TheSimulatedProbeWithItsHandPassesEveryStep) {
  SimBench b;
  const BenchReport r = b.run();
  ASSERT_EQ(r.steps.size(), 6u);
  for (const StepResult& s : r.steps) EXPECT_EQ(s.outcome, StepResult::kPassed) << s.name << ": " << reportText(r);
  EXPECT_TRUE(r.passed());
  // Every tick a report, 1 ms apart; both buttons seen as the hand pressed them.
  const StepResult* rep = step(r, "reports");
  EXPECT_NEAR(rep->figures["rate_hz"].get<double>(), 1000.0, 2.0);
  EXPECT_EQ(rep->figures["buttons"].size(), 2u);
  // The hand moved 40 mm along each axis: 40 mm reported.
  for (const char* a : {"x", "y", "z"})
    EXPECT_NEAR(step(r, "axes")->figures["axes"][a]["ratio"].get<double>(), 1.0, 0.01) << a;
  // The sweep reached the hand's reach (60 mm each way), and a little past it (the
  // handle's mass overshoots the firm grip's spring).
  const auto size = step(r, "workspace")->figures["size_mm"];
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(size[size_t(a)].get<double>(), 120.0, 6.0);
  // 1 N against the light grip (0.1 N/mm): F / k = 10 mm along the force.
  for (const char* a : {"x", "y", "z"}) {
    const auto moved = step(r, "force_direction")->figures["axes"][a]["moved_mm"];
    const int i = a[0] - 'x';
    EXPECT_NEAR(moved[size_t(i)].get<double>(), 10.0, 0.3) << a;
  }
  // The 100 g mass on the 0.5 N/mm spring: m g / k = 1.962 mm, the spring as commanded.
  EXPECT_NEAR(step(r, "force_scale")->figures["deflection_mm"].get<double>(), 0.1 * 9.81 / 0.5, 0.02);
  EXPECT_NEAR(b.c.force_ratio, 1.0, 0.01);
  EXPECT_EQ(b.raw->lastForce(), glm::dvec3(0.0)) << "the bench leaves the probe safe";
}

// Each wrong figure a config can hold, on the same device, is caught and named; the
// corrections the bench finds, composed into the calibration, make the device pass.
TEST(ProbeBench, EachWrongCalibrationIsCaughtNamedAndCorrected) {
  struct Case {
    const char* what;
    ProbeCalibration cal;
    const char* step;
    const char* named;
  };
  std::vector<Case> cases(4);
  cases[0] = {"y inverted", {}, "axes", "axis y is inverted"};
  cases[0].cal.axis_sign = {1.0, -1.0, 1.0};
  cases[1] = {"x scale doubled", {}, "axes", "axis x scale: 80.0 mm reported for 40 mm moved (2.00x"};
  cases[1].cal.axis_scale = {2.0, 1.0, 1.0};
  cases[2] = {"z force flipped", {}, "force_direction", "force z is inverted"};
  cases[2].cal.force_sign = {1.0, 1.0, -1.0};
  cases[3] = {"force at half", {}, "force_scale", "renders 0.50x the force commanded"};
  cases[3].cal.force_scale = 0.5;
  for (const Case& k : cases) {
    SimBench b(k.cal);
    const BenchReport r = b.run();
    EXPECT_FALSE(r.passed()) << k.what;
    EXPECT_TRUE(mentions(step(r, k.step), k.named)) << k.what << "\n" << reportText(r);
    // The fix, as --write-config composes it.
    ProbeCalibration fixed = k.cal;
    fixed.axis_sign *= b.c.axis_sign;
    fixed.axis_scale *= b.c.axis_scale;
    fixed.force_sign *= b.c.force_sign;
    if (b.c.force_ratio > 0.0) fixed.force_scale /= b.c.force_ratio;
    SimBench again(fixed);
    const BenchReport r2 = again.run();
    EXPECT_TRUE(r2.passed()) << k.what << " corrected\n" << reportText(r2);
  }
}

// A wall rendered from a sample held over each 1 ms tick is stable up to K = 2b/T for a
// handle with damping b (Colgate and Schenkel, "Passivity of a class of sampled-data
// systems", 1997; the exact zero-order-hold limit for this handle, 0.2 kg on a 0.1 N/mm
// grip, is 2.0018 N/mm). With b = 0.001 N s/mm that is 2 N/mm: the bench's stable
// stiffness must be within a rung or two of it.
// The stability step alone: a ladder from 0.5 N/mm by `ratio`, 1 s rungs.
BenchSettings stabilityOnly(double ratio) {
  BenchSettings s = quick();
  s.steps = {"stability"};
  s.ladder_start_n_per_mm = 0.5;
  s.ladder_ratio = ratio;
  s.rung_s = 1.0;
  return s;
}

TEST(ProbeBench, TheStableStiffnessIsTheSampledWallsPublishedLimit) {
  const BenchSettings s = stabilityOnly(1.1);
  SimBench b({}, s);
  b.script.hand.damping_n_s_per_mm = 0.001;
  // Rebuilt with the lightly damped hand.
  auto p = std::make_unique<SimProbe>([] {
    ProbeScript ps;
    ps.hand.on = true;
    ps.hand.damping_n_s_per_mm = 0.001;
    return ps;
  }());
  b.hand = std::make_unique<SimIntegrator>(*p, glm::dvec3(-60.0), glm::dvec3(60.0), 0.001);
  b.raw = p.get();
  b.probe = std::move(p);
  b.probe->open();
  const BenchReport r = b.run();
  const double limit = 2.0 * 0.001 / 0.001;
  ASSERT_TRUE(b.c.stability_measured);
  EXPECT_GT(b.c.stable_k_n_per_mm, limit / (1.1 * 1.1)) << reportText(r);
  EXPECT_LT(b.c.stable_k_n_per_mm, limit * 1.1) << reportText(r);
  const auto osc = step(r, "stability")->figures["oscillated_at_n_per_mm"];
  ASSERT_FALSE(osc.is_null()) << "the ladder went past the limit and saw the oscillation";
  EXPECT_GT(osc.get<double>(), limit / 1.1);
  std::printf("stable to %.3f N/mm, oscillated at %.3f N/mm; 2b/T = %.3f N/mm\n", b.c.stable_k_n_per_mm, osc.get<double>(), limit);
}

// The oscillation test judges what the handle keeps doing, not one jolt: ringing that
// dies away is stable wherever it falls in the rung; motion that holds or grows is not.
TEST(ProbeBench, AnOscillationIsMotionThatLastsNotAJoltThatDiesAway) {
  auto rung = [](auto z) {
    std::vector<Sample> s(800);
    for (size_t i = 0; i < s.size(); ++i) s[i].position_mm = glm::dvec3(0.0, 0.0, z(double(i) * 1e-3));
    return s;
  };
  const double w = 2.0 * M_PI * 17.0;  // a 0.1 kg handle on a 1.14 N/mm wall rings at about 17 Hz
  // A jolt at 85 % of the rung (a host stall), ringing down with a 30 ms time constant.
  const auto jolt = rung([&](double t) { return t < 0.68 ? 0.0 : 0.5 * std::exp(-(t - 0.68) / 0.03) * std::sin(w * (t - 0.68)); });
  EXPECT_FALSE(oscillating(jolt, 0, jolt.size(), 2, 0.03));
  const auto tap = rung([&](double t) { return 0.2 * std::exp(-t / 0.05) * std::sin(w * t); });
  EXPECT_FALSE(oscillating(tap, 0, tap.size(), 2, 0.03));
  const auto growing = rung([&](double t) { return 0.01 * std::exp(t / 0.3) * std::sin(w * t); });
  EXPECT_TRUE(oscillating(growing, 0, growing.size(), 2, 0.03));
  const auto capped = rung([&](double t) { return 2.0 * std::sin(w * t); });  // grown to the force cap's limit cycle
  EXPECT_TRUE(oscillating(capped, 0, capped.size(), 2, 0.03));
  const auto noise = rung([&](double t) { return 0.01 * std::sin(w * t); });  // under the threshold: the sensor
  EXPECT_FALSE(oscillating(noise, 0, noise.size(), 2, 0.03));
}

// Steps like SteppedClock, but over [from, to) the host takes stall_ns more before each
// wake-up (a VM preempted over and over): the loop runs at a few hundred hertz, the force
// of each tick held all that while.
class StallingClock final : public ClockSource {
 public:
  StallingClock(int64_t from, int64_t to, int64_t stall_ns) : from_(from), to_(to), stall_(stall_ns) {}
  int64_t now() noexcept override { return t_.load(); }
  void sleepUntil(int64_t until) noexcept override {
    if (until >= from_ && until < to_) until = std::max(until, t_.load()) + stall_;
    if (until > t_.load()) t_.store(until);
  }

 private:
  std::atomic<int64_t> t_{1'000'000'000};
  int64_t from_, to_, stall_;
};

// The device's stream stalls where the loop does not: over a window of the loop's clock
// a reading gets through only every hold_ns (the rest repeat the last, with its
// sequence), and so do the commands (the rest are dropped, the last force held), as
// when the device thread, or an emulator's side of the cable, is held off the CPU.
class StallingStream final : public Probe {
 public:
  StallingStream(Probe& inner, int64_t from, int64_t to, int64_t hold_ns) : in_(inner), from_(from), to_(to), hold_(hold_ns) {}
  void open() override {}
  const ProbeCapabilities& capabilities() const noexcept override { return in_.capabilities(); }
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override {
    passing_ = hold_ <= 0 || now_ns < from_ || now_ns >= to_ || now_ns >= next_;
    if (passing_) {
      last_st_ = in_.read(last_, now_ns);
      next_ = now_ns + hold_;
    }
    out = last_;
    return last_st_;
  }
  IoStatus write(const ProbeCommand& cmd) noexcept override { return passing_ ? in_.write(cmd) : IoStatus::kOk; }
  void setSafe() noexcept override { in_.setSafe(); }

 private:
  Probe& in_;
  int64_t from_, to_, hold_, next_ = 0;
  bool passing_ = true;
  ProbeState last_;
  IoStatus last_st_ = IoStatus::kNoData;
};

// The stability step alone on the lightly damped simulated hand (2b/T = 2 N/mm at
// 1 kHz), its ladder from 0.5 N/mm by 1.5. The settle phase is 1 s; over the first rung
// after its first 0.1 s (0.5 N/mm, a quarter of that limit) either the loop's ticks come
// stall_ns apart, or the device's readings and commands get through every hold_ns: at
// 5-6 ms, 2b/T is 0.33-0.4 N/mm, and that rung oscillates.
struct StabilityRun {
  double stable_n_per_mm = 0.0;
  int reruns = -1, confirmed = -1;
};
StabilityRun stabilityWithAStall(int64_t stall_ns, int64_t hold_ns) {
  ProbeScript ps;
  ps.hand.on = true;
  ps.hand.damping_n_s_per_mm = 0.001;
  SimProbe sim(ps);
  SimIntegrator hand(sim, glm::dvec3(-60.0), glm::dvec3(60.0), 0.001);
  sim.open();
  BenchContext c;
  c.settings = stabilityOnly(1.5);
  c.backend = "sim";
  std::atomic<bool> stop{false};
  const int64_t t0 = 1'000'000'000, from = t0 + 1'100'000'000, to = t0 + 2'000'000'000;
  StallingClock clock(from, to, stall_ns);
  StallingStream stream(sim, from, to, hold_ns);
  const BenchReport r = runBench(stream, &hand, c, {}, stop, clock);
  const auto& f = step(r, "stability")->figures;
  return {c.stable_k_n_per_mm, f["rerun_rungs"].get<int>(), f["confirmed_rungs"].get<int>()};
}

// A rung that oscillates after the host stalled the loop is run again and judged on the
// rerun: the stable stiffness is the device's, as on a quiet machine. And a rung that
// oscillates undisturbed is run once more to confirm it before the ladder stops there.
TEST(ProbeBench, ARungThatOscillatesAfterAHostStallIsRunAgain) {
  const StabilityRun quiet = stabilityWithAStall(0, 0), stalled = stabilityWithAStall(5'000'000, 0);
  EXPECT_EQ(quiet.reruns, 0);
  EXPECT_EQ(quiet.confirmed, 1) << "the rung where the wall first oscillated was run once more, and oscillated again";
  EXPECT_GT(quiet.stable_n_per_mm, 0.5);
  EXPECT_EQ(stalled.reruns, 1) << "the stalled rung oscillated, and was run again";
  EXPECT_EQ(stalled.stable_n_per_mm, quiet.stable_n_per_mm) << "the stall is the host's, not the device's";
  std::printf("stable to %.3f N/mm quiet, %.3f N/mm with the loop stalled (%d rung(s) run again)\n", quiet.stable_n_per_mm,
              stalled.stable_n_per_mm, stalled.reruns);
}

// The same where the device's readings stalled and the loop ran steadily.
TEST(ProbeBench, ARungThatOscillatesWhileTheDevicesStreamStalledIsRunAgain) {
  const StabilityRun quiet = stabilityWithAStall(0, 0), stalled = stabilityWithAStall(0, 6'000'000);
  EXPECT_EQ(stalled.reruns, 1) << "the stalled rung oscillated, and was run again";
  EXPECT_EQ(stalled.stable_n_per_mm, quiet.stable_n_per_mm) << "the stall is the device thread's, not the device's";
  std::printf("stable to %.3f N/mm quiet, %.3f N/mm with the readings stalled (%d rung(s) run again, %d confirmed)\n",
              quiet.stable_n_per_mm, stalled.stable_n_per_mm, stalled.reruns, stalled.confirmed);
}

// A person moves when the prompt says, not on the bench's clock: the axes step finds
// each hold wherever it fell in its window, half a quarter early or late, with the
// previous axis still coming back as the window opens.
TEST(ProbeBench, TheAxesStepFindsEachHoldWhateverTheIntegratorsTiming) {
  for (double shift_s : {-0.4, 0.0, 0.45}) {
    BenchContext c;
    c.settings = quick();  // axes: 2 s an axis, quarters of 0.5 s
    c.rest_known = true;
    c.rest_mm = glm::dvec3(0.0);
    std::string why;
    StepRun r;
    r.phases = planStep("axes", c, why);
    ASSERT_EQ(r.phases.size(), 12u);
    const double q = c.settings.axis_s / 4.0;
    // Where a person's hand is at bench time t: the plan's own motion, shifted in time,
    // with x read at twice its scale.
    const auto at = [&](double t) {
      glm::dvec3 p(0.0);
      for (int a = 0; a < 3; ++a) {
        const double u = t - shift_s - a * c.settings.axis_s;  // into this axis's window
        double k = 0.0;
        if (u >= q && u < 2 * q) k = (u - q) / q;
        else if (u >= 2 * q && u < 3 * q) k = 1.0;
        else if (u >= 3 * q && u < 4 * q) k = 1.0 - (u - 3 * q) / q;
        p[a] += k * c.settings.travel_mm * (a == 0 ? 2.0 : 1.0);
      }
      return p;
    };
    for (int i = 0; i < int(3 * c.settings.axis_s * 1000); ++i) {
      Sample x;
      x.t_s = float(i * 1e-3);
      x.phase = uint16_t(std::min(11, int(i * 1e-3 / q)));
      x.fresh = true;
      x.now_ns = int64_t(i) * 1000000;
      x.position_mm = at(i * 1e-3);
      r.samples.push_back(x);
    }
    const StepResult res = analyseStep("axes", r, c);
    EXPECT_NEAR(res.figures["axes"]["x"]["ratio"].get<double>(), 2.0, 0.01) << shift_s;
    EXPECT_NEAR(res.figures["axes"]["y"]["ratio"].get<double>(), 1.0, 0.01) << shift_s;
    EXPECT_NEAR(res.figures["axes"]["z"]["ratio"].get<double>(), 1.0, 0.01) << shift_s;
    ASSERT_EQ(res.failures.size(), 1u) << shift_s << ": " << (res.failures.empty() ? "" : res.failures[0]);
    EXPECT_NE(res.failures[0].find("axis x scale"), std::string::npos) << res.failures[0];
  }
}

TEST(ProbeBench, ADisconnectZeroesTheForceThatTickAndFailsTheStep) {
  ProbeScript ps;
  ps.hand.on = true;
  ps.disconnects = {{0.7, 0.2}};
  auto p = std::make_unique<SimProbe>(ps);
  SimIntegrator hand(*p, glm::dvec3(-60.0), glm::dvec3(60.0), ps.hand.damping_n_s_per_mm);
  p->open();
  SteppedClock clock;
  std::atomic<bool> stop{false};
  BenchLoop loop(*p, &hand, 4.0, clock);
  Phase push;
  push.seconds = 1.5;
  push.law.kind = ForceLaw::kConstant;
  push.law.force_n = {1.0, 0.0, 0.0};
  push.hand.to_mm = glm::dvec3(0.0);
  push.hand.grip_n_per_mm = 0.1;
  const StepRun run = loop.run({push}, stop);
  size_t faulted = 0;
  for (const Sample& s : run.samples) {
    if (s.status == IoStatus::kDisconnected) {
      ++faulted;
      EXPECT_EQ(s.force_n, glm::dvec3(0.0)) << "at " << s.t_s << " s";
    }
  }
  EXPECT_NEAR(double(faulted), 200.0, 2.0);
  BenchContext c;
  c.settings = quick();
  const StepResult res = analyseStep("force_direction", run, c);
  EXPECT_EQ(res.outcome, StepResult::kFailed);
  ASSERT_FALSE(res.failures.empty());
  EXPECT_NE(res.failures[0].find("disconnected on 200"), std::string::npos) << res.failures[0];
  EXPECT_NE(res.failures[0].find("1 time;"), std::string::npos) << res.failures[0];
}

TEST(ProbeBench, TheForceStaysUnderTheBenchsCapAndTheDevicesLimitAndAStopLeavesItSafe) {
  ProbeScript ps;
  ps.hand.on = true;
  ps.max_force_n = 1.5;
  auto p = std::make_unique<SimProbe>(ps);
  SimIntegrator hand(*p, glm::dvec3(-60.0), glm::dvec3(60.0), ps.hand.damping_n_s_per_mm);
  p->open();
  SteppedClock clock;
  std::atomic<bool> stop{false};
  Phase shove;
  shove.seconds = 0.5;
  shove.law.kind = ForceLaw::kConstant;
  shove.law.force_n = {30.0, 0.0, 40.0};
  for (double cap : {1.0, 4.0}) {
    BenchLoop loop(*p, &hand, cap, clock);
    const StepRun run = loop.run({shove}, stop);
    double most = 0.0;
    for (const Sample& s : run.samples) most = std::max(most, glm::length(s.force_n));
    EXPECT_NEAR(most, std::min(cap, 1.5), 1e-9) << "cap " << cap;
  }
  stop = true;  // Ctrl+C
  BenchLoop loop(*p, &hand, 4.0, clock);
  const StepRun run = loop.run({shove}, stop);
  EXPECT_TRUE(run.interrupted);
  EXPECT_EQ(p->lastForce(), glm::dvec3(0.0));
}

TEST(ProbeBench, TheCalibratedConfigComposesTheFixesAndReadsBack) {
  test::TempDir dir;
  const std::string in = dir.file("falcon.json"), out = dir.file("out/falcon_calibrated.json");
  std::filesystem::create_directories(dir.file("out"));
  std::ofstream(in) << R"({"$schema": "schema/device-usb.schema.json", "name": "Falcon", "backend": "falcon",
    "vendor_id": "0x0403", "product_id": "0xcb48", "max_force_n": 8.9, "max_stiffness_n_per_mm": 1.5,
    "workspace_mm": [[-50, -50, 70], [50, 50, 160]], "geometry": {"newton_mm_per_count": 0.2},
    "calibration": {"axis_sign": [1, -1, 1]}})";
  BenchContext c;
  c.axis_sign = {-1.0, -1.0, 1.0};  // x found inverted; y read right once flipped back
  c.force_ratio = 0.5;
  c.stability_measured = true;
  c.stable_k_n_per_mm = 1.2;
  c.workspace_measured = true;
  c.workspace_min_mm = {-40.0, -45.0, 72.0};
  c.workspace_max_mm = {40.0, 55.0, 150.0};
  std::vector<std::string> changes;
  const std::string text = calibratedConfig(in, out, c, &changes);
  std::ofstream(out) << text;
  const UsbProbeConfig back = UsbProbeConfig::load(out);
  EXPECT_EQ(back.calibration.axis_sign, glm::dvec3(-1.0, 1.0, 1.0));
  EXPECT_NEAR(back.geometry.newton_mm_per_count, 0.1, 1e-9);
  EXPECT_NEAR(back.calibration.stable_stiffness_n_per_mm, 1.2, 1e-9);
  // The swept box, in the frame the backend reports (the new mapping undone).
  EXPECT_NEAR(back.workspace_min_mm.x, -40.0, 1e-9);
  EXPECT_NEAR(back.workspace_max_mm.x, 40.0, 1e-9);
  EXPECT_NEAR(back.workspace_min_mm.y, -55.0, 1e-9);
  EXPECT_NEAR(back.workspace_max_mm.y, 45.0, 1e-9);
  EXPECT_NE(text.find("\"$schema\": \"../schema/device-usb.schema.json\""), std::string::npos) << text;
  EXPECT_GE(changes.size(), 4u);
  EXPECT_THROW((void)calibratedConfig("", out, c, nullptr), InputError) << "the simulated probe has no config to write";
}

TEST(ProbeBench, ABadScriptNamesItsField) {
  const auto refused = [](const char* json, const char* field) {
    try {
      (void)BenchSettings::parse(json, "bench.json");
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << json << " was accepted";
  };
  refused(R"({"steps": ["axes", "wobble"]})", "steps[1]");
  refused(R"({"steps": ["axes", "axes"]})", "listed twice");
  refused(R"({"gravity": "down"})", "gravity");
  refused(R"({"seconds": {"axis": 0.1}})", "seconds.axis");
  refused(R"({"travel": 40})", "travel_mm");  // the nearest key
  const BenchSettings s = BenchSettings::parse(R"({"steps": ["stability", "reports"], "gravity": "+x"})", "bench.json");
  EXPECT_TRUE(s.wants("reports"));
  EXPECT_FALSE(s.wants("axes"));
  EXPECT_EQ(s.gravity, glm::dvec3(1.0, 0.0, 0.0));
}

// The calibration block as every session applies it.
TEST(Calibration, MapsPositionsForcesTheWorkspaceAndTheStiffnessLimit) {
  ProbeScript ps;
  ps.hand.on = true;
  ps.max_stiffness_n_per_mm = 3.0;
  auto p = std::make_unique<SimProbe>(ps);
  SimProbe* raw = p.get();
  LatestValue<SimHandTarget> target;
  SimHandTarget t;
  t.position_mm = {10.0, 20.0, 30.0};
  target.publish(t);
  raw->steer(&target, glm::dvec3(0.0), glm::dvec3(100.0));
  ProbeCalibration c;
  c.axis_sign = {1.0, -1.0, 1.0};
  c.axis_scale = {2.0, 1.0, 1.0};
  c.force_sign = {1.0, 1.0, -1.0};
  c.force_scale = 0.5;
  c.stable_stiffness_n_per_mm = 1.2;
  CalibratedProbe cal(std::move(p), c);
  cal.open();
  ProbeState s;
  ASSERT_EQ(cal.read(s, 1'000'000'000), IoStatus::kOk);
  EXPECT_EQ(s.position_mm, glm::dvec3(20.0, -20.0, 30.0));
  EXPECT_EQ(cal.capabilities().workspace_min_mm, glm::dvec3(0.0, -100.0, 0.0));
  EXPECT_EQ(cal.capabilities().workspace_max_mm, glm::dvec3(200.0, 0.0, 100.0));
  EXPECT_EQ(cal.capabilities().max_stiffness_n_per_mm, 1.2);
  ASSERT_EQ(cal.write({{1.0, 1.0, 1.0}}), IoStatus::kOk);
  // y flips with its axis, z by its force sign; all at half.
  EXPECT_EQ(raw->lastForce(), glm::dvec3(0.5, -0.5, -0.5));
  ASSERT_EQ(cal.write({{100.0, 0.0, 0.0}}), IoStatus::kOk);
  EXPECT_LE(glm::length(raw->lastForce()), ps.max_force_n + 1e-12) << "clamped to the device's limit";
  // Read from a config, with its field named when wrong.
  EXPECT_THROW((void)HidMap::parse(R"({"backend": "hid", "match": [{"vendor_id": 1, "product_id": 2}],
      "reports": [{"id": 1, "length": 4, "axes": [{"axis": "x", "offset": 1, "type": "int16", "scale": 1}]}],
      "calibration": {"axis_sign": [1, 2, 1]}})",
                                   "map.json"),
               InputError);
}

}  // namespace
}  // namespace microsim::bench
