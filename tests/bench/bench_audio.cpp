// The instruments' sound: what a 5 ms block costs to synthesise, against the 5 ms it
// lasts, and the latency from a tick's parameters (a change in contact) to the sound
// leaving the device, through OpenAL Soft's null backend (a device that plays into
// nothing at the real rate) with the shipped config/alsoft.conf.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include "devices/clock.h"
#include "rt/audio/instrument_synth.h"
#include "rt/audio/sound_thread.h"
#include "tests/live_sound.h"

namespace {
using namespace microsim;

SoundParams everything() {
  SoundParams p;
  p.drill_speed = 1.0;
  p.drill_rot_hz = 1000.0;
  p.drill_load = 0.4;
  p.cutting = true;
  p.cut_hardness = 1.0;
  p.aspirator_on = true;
  p.occlusion = 0.5;
  p.over_limit = true;
  return p;
}

void BM_SynthBlock(benchmark::State& state) {
  InstrumentSynth synth(SynthSettings{});
  float block[SoundThread::kBlock];
  const SoundParams p = everything();
  for (auto _ : state) {
    synth.render(p, 0.5, block, SoundThread::kBlock);
    benchmark::DoNotOptimize(block);
  }
  const double block_s = double(SoundThread::kBlock) / SoundThread::kSampleRate;
  state.counters["of_realtime"] = benchmark::Counter(double(state.iterations()) * block_s, benchmark::Counter::kIsRate |
                                                                                              benchmark::Counter::kInvert);
}
BENCHMARK(BM_SynthBlock);

void BM_SoundLatency(benchmark::State& state) {
  for (auto _ : state) {
    test::LiveSound live(/*force_null=*/false);
    // Two seconds of a 1 kHz haptic thread, the contact changing every 100 ms.
    const SoundReport r = live.play(2000, [](int ms) {
      SoundParams p = everything();
      p.cutting = (ms / 100) % 2 == 0;
      return p;
    });
    if (!r.played) state.SkipWithError(("no audio: " + r.warning).c_str());
    state.counters["latency_p50_ms"] = r.latency_p50_ms;
    state.counters["latency_p99_ms"] = r.latency_p99_ms;
    state.counters["device_ms"] = r.device_latency_ms;
    state.counters["underruns"] = double(r.underruns);
  }
}
BENCHMARK(BM_SoundLatency)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
