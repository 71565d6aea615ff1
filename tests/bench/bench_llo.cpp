// LLO encode/decode throughput on the real head scan (ch2, 181x217x181 padded to
// 256^3, 8^3 bricks), with a memcpy of the same bytes as the physical reference.
// Run: build/tests/bench/bench_llo --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>

#include "scene/llo_encode.h"
#include "scene/nifti_io.h"
#include "scene/phantom.h"

namespace {
using namespace microsim;

const Volume& headScan() {
  static const Volume v = std::filesystem::exists(MICROSIM_CH2) ? readNifti(MICROSIM_CH2) : makeCraniotomyPhantom(256);
  return v;
}

// The padded cube's voxel count: what the encoder covers.
int64_t cubeVoxels(const Volume& v) {
  const int64_t e = int64_t(1) << paddedLog2(v.dims);
  return e * e * e;
}

void BM_MemcpyVolume(benchmark::State& s) {
  const Volume& v = headScan();
  std::vector<uint8_t> dst(v.samples.size());
  for (auto _ : s) {
    std::memcpy(dst.data(), v.samples.data(), v.samples.size());
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  s.SetItemsProcessed(s.iterations() * int64_t(v.samples.size()));
  s.SetBytesProcessed(s.iterations() * int64_t(v.samples.size()));
}
BENCHMARK(BM_MemcpyVolume)->Unit(benchmark::kMillisecond);

void BM_EncodeHead(benchmark::State& s) {
  const Volume& v = headScan();
  const LloParams p{8, s.range(0) == 0 ? 0.0 : double(s.range(0)), 0};
  size_t bytes = 0;
  for (auto _ : s) {
    Llo llo = encodeLlo(v, p);
    bytes = llo.storedBytes();
    benchmark::DoNotOptimize(llo);
  }
  // Items: voxels of the real scan read (the padding is implicit zero).
  s.SetItemsProcessed(s.iterations() * int64_t(v.samples.size()));
  s.SetBytesProcessed(s.iterations() * int64_t(v.samples.size()));
  s.counters["cube_voxels_per_s"] = benchmark::Counter(double(cubeVoxels(v)) * double(s.iterations()), benchmark::Counter::kIsRate);
  s.counters["llo_over_raw"] = double(bytes) / double(v.samples.size());
}
BENCHMARK(BM_EncodeHead)->Arg(0)->Arg(4)->Arg(16)->Unit(benchmark::kMillisecond);

void BM_DecodeCube(benchmark::State& s) {
  const Llo llo = encodeLlo(headScan(), {8, 0.0, 0});
  std::vector<uint8_t> samples, labels;
  for (auto _ : s) {
    llo.decodeCube(samples, labels);
    benchmark::DoNotOptimize(samples.data());
  }
  s.SetItemsProcessed(s.iterations() * cubeVoxels(headScan()));
}
BENCHMARK(BM_DecodeCube)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
