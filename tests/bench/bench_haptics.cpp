// The haptic tick's work with an instrument in contact: a 6 mm cutting burr (radius 3 mm)
// pressed by the simulated hand into the skull of the craniotomy scenario on ch2 (1 mm
// voxels) and on ch2 resampled to 0.5 mm (nearest label, so the tissues are the same),
// the drill running: shape contact, Archard wear and the edit record, each tick timed.
// The baseline in the same run: the same loop with the tool in free air above the head.
// Counters: p50_us, p99_us, max_us of the tick's work; removed_mm3 in the run.
// Run: build/tests/bench/bench_haptics --benchmark_min_time=1 (needs mricron-data).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "devices/sim_probe.h"
#include "rt/haptic_loop.h"
#include "rt/sim/scenario.h"
#include "rt/sim/simulator.h"
#include "scene/instruments/contact_field.h"
#include "scene/llo_encode.h"
#include "scene/volume_source.h"

namespace {
using namespace microsim;

const char* kScenario = MICROSIM_SOURCE_DIR "/config/scenarios/craniotomy.json";

// The scenario's volume with its labels (ch2 with the tumour and vessel), at 1 mm or
// upsampled to 0.5 mm by nearest voxel.
const Volume& head(int upsample) {
  static std::vector<std::unique_ptr<Volume>> cache(3);
  if (!cache[size_t(upsample)]) {
    const Scenario sc = loadScenario(kScenario);
    Volume v = loadVolume(sc.volume, sc.source);
    if (upsample > 1) {
      Volume f;
      f.dims = v.dims * upsample;
      f.spacing_mm = v.spacing_mm / double(upsample);
      f.window = v.window;
      f.samples.resize(f.voxelCount());
      f.labels.resize(f.voxelCount());
      for (int z = 0; z < f.dims.z; ++z)
        for (int y = 0; y < f.dims.y; ++y)
          for (int x = 0; x < f.dims.x; ++x) {
            const size_t i = v.index(x / upsample, y / upsample, z / upsample), o = f.index(x, y, z);
            f.samples[o] = v.samples[i];
            f.labels[o] = v.labels[i];
          }
      v = std::move(f);
    }
    cache[size_t(upsample)] = std::make_unique<Volume>(std::move(v));
  }
  return *cache[size_t(upsample)];
}

// Along the microscope's axis through the tumour (scripts/make_craniotomy_probe.py):
// the skull lies 12.5-24 mm up it. The hand aims 20 mm up, into the bone; `air` keeps
// it 60 mm up, in free air.
std::string script(bool air) {
  const double az = 20.0 * M_PI / 180.0, el = 70.0 * M_PI / 180.0;
  const glm::dvec3 a(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const auto at = [&](double s) {
    const glm::dvec3 p = glm::dvec3(120, 130, 122) + s * a;
    return "[" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + "]";
  };
  return R"({"max_force_n": 4.0, "hand": {"mass_kg": 0.2, "stiffness_n_per_mm": 0.5, "damping_n_s_per_mm": 0.005},
    "waypoints": [{"position_mm": )" + at(60) + R"(, "cut": true, "dwell_s": 0.3},
                  {"position_mm": )" + at(air ? 60 : 20) + R"(, "speed_mm_s": 40, "cut": true, "dwell_s": 1000}]})";
}

void drillTicks(benchmark::State& s, int upsample, bool air) {
  if (!std::filesystem::exists("/usr/share/mricron/templates/ch2.nii.gz")) {
    s.SkipWithError("needs mricron-data");
    return;
  }
  const Volume& v = head(upsample);
  Llo llo = encodeLlo(v, {8, 0.0, 0}, nullptr, 16384, 16384);
  const TissueTable tissues;
  SceneBuffer buffer(1 << 20);
  SimProbe probe(ProbeScript::parse(script(air), "bench"));
  probe.open();
  HapticConfig cfg;
  cfg.realtime.enable = false;
  const Scenario sc = loadScenario(kScenario);
  toolsInto(cfg, sc, llo.meta());
  cfg.worn_bricks = 16384;
  HapticLoop loop(probe, llo, tissues, buffer, cfg);
  // Reach the bone (or the air) and start drilling before timing: 1.5 s.
  int64_t k = 0;
  CutRecord r;
  for (; k < 1500; ++k) {
    loop.tick(k * 1000000, 1000000);
    while (buffer.consumeEditFromRender(r)) {
    }
  }
  const double removed0 = loop.stats().removed.material[2];
  std::vector<double> us;
  us.reserve(1 << 20);
  for (auto _ : s) {
    const auto t0 = std::chrono::steady_clock::now();
    loop.tick(k * 1000000, 1000000);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    ++k;
    while (buffer.consumeEditFromRender(r)) {
    }
  }
  std::sort(us.begin(), us.end());
  const auto q = [&](double f) { return us.empty() ? 0.0 : us[std::min(us.size() - 1, size_t(f * double(us.size())))]; };
  s.counters["p50_us"] = q(0.5);
  s.counters["p99_us"] = q(0.99);
  s.counters["max_us"] = us.empty() ? 0.0 : us.back();
  const glm::dvec3 sp = llo.meta().spacing_mm;
  s.counters["removed_mm3"] = (loop.stats().removed.material[2] - removed0) * sp.x * sp.y * sp.z;
}

// The contact field's build at load (scene/instruments/contact_field.h): once a session.
void contactField(benchmark::State& s, int upsample) {
  if (!std::filesystem::exists("/usr/share/mricron/templates/ch2.nii.gz")) {
    s.SkipWithError("needs mricron-data");
    return;
  }
  const Llo llo = encodeLlo(head(upsample), {8, 0.0, 0}, nullptr, 16384, 16384);
  const TissueTable tissues;
  for (auto _ : s) {
    ContactField f(llo, tissues);
    benchmark::DoNotOptimize(f.at(1, 1, 1, false));
  }
}
void BM_ContactField_Ch2(benchmark::State& s) { contactField(s, 1); }
void BM_ContactField_Half_mm(benchmark::State& s) { contactField(s, 2); }
BENCHMARK(BM_ContactField_Ch2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ContactField_Half_mm)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_DrillInBone_Ch2(benchmark::State& s) { drillTicks(s, 1, false); }
void BM_DrillInBone_Half_mm(benchmark::State& s) { drillTicks(s, 2, false); }
void BM_FreeAir_Ch2(benchmark::State& s) { drillTicks(s, 1, true); }
BENCHMARK(BM_FreeAir_Ch2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DrillInBone_Ch2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DrillInBone_Half_mm)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
