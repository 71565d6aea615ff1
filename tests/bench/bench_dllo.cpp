// The Dynamic LLO against the naive 4D player, on the bolus phantom (128^3 x 64 steps
// and 256^3 x 32) and the real 4D files from python3-nibabel:
//   storage: LLO1 + sum(dLLOk) against sum(LLOk) and against raw (counters);
//   per step: apply the dLLO + upload the changed bricks (DLLO player) against
//   re-uploading the whole frame as one 3D texture (naive player, frames held raw in
//   memory), and decoding each frame's own LLO then uploading it (naive player that
//   stores LLOk), all on GL.
// Run: build/tests/bench/bench_dllo
#include <benchmark/benchmark.h>

#include <filesystem>
#include <chrono>
#include <map>

#include "render/dllo_player.h"
#include "render/gl_util.h"
#include "scene/dllo_encode.h"

namespace {
using namespace microsim;

struct Series {
  std::string name;
  DlloSeries s;
  Encode4dStats st;
  double encode_ms = 0;
  std::vector<std::vector<uint8_t>> dense;  // each frame's cube, for the naive player
  std::vector<Llo> llos;                    // each frame's own LLO, for the decoding naive player
};

GlContext& glCtx() {
  static std::unique_ptr<GlContext> c = GlContext::createHeadless();
  return *c;
}

Series& series(const std::string& spec) {
  static std::map<std::string, std::unique_ptr<Series>> cache;
  auto& slot = cache[spec];
  if (!slot) {
    slot = std::make_unique<Series>();
    slot->name = spec;
    const Volume4D v = loadVolume4D(spec);
    const auto t0 = std::chrono::steady_clock::now();
    slot->s = encode4d(v, {8, 0.0, 0}, 0, &slot->st);
    slot->encode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    // The naive player's frames, decoded up front (its cost is the upload, not the decode).
    Llo work = slot->s.first;
    std::vector<uint8_t> labels;
    for (int k = 1; k <= slot->s.frames(); ++k) {
      if (k > 1) (void)applyDllo(work, slot->s.deltas[size_t(k - 2)]);
      slot->dense.emplace_back();
      work.decodeCube(slot->dense.back(), labels);
      slot->llos.push_back(work);
    }
  }
  return *slot;
}

void storageCounters(benchmark::State& st, const Series& s) {
  st.counters["frames"] = s.s.frames();
  st.counters["raw_bytes"] = double(s.st.raw_bytes);
  st.counters["llo_bytes_total"] = double(s.st.llo_bytes_total);
  st.counters["dllo_bytes"] = double(s.st.dllo_bytes);
  st.counters["dllo_vs_llos"] = double(s.st.llo_bytes_total) / double(s.st.dllo_bytes);
  st.counters["dllo_vs_raw"] = double(s.st.raw_bytes) / double(s.st.dllo_bytes);
  st.counters["encode_ms"] = s.encode_ms;
}

// One step of the looping DLLO player: apply + upload of changed bricks (+ glFinish).
// The wrap from the last frame back to the first (the player's dLLO from LLO_N to
// LLO1, which undoes the whole series at once) is timed apart, as wrap_ms.
// BM_DlloStepBorderless: the same over a borderless atlas, which re-sends only the
// changed bricks, never a neighbour's border. BM_DlloStepDense: the dense renderer,
// which re-sends the changed leaves' voxels into the dense scan.
void BM_DlloStep(benchmark::State& st, const std::string& spec, AtlasBorders borders, Proxies proxies) {
  glCtx();
  Series& s = series(spec);
  DlloPlayer player(s.s, TransferFunction(), borders, proxies);
  size_t bytes = 0, calls = 0, steps = 0, wraps = 0;
  double apply_ms = 0, upload_ms = 0, wrap_ms = 0;
  for (auto _ : st) {
    if (player.frame() >= player.frames()) {
      const StepStats w = player.step(true);
      glFinish();
      wrap_ms += w.apply_ms + w.upload_ms;
      ++wraps;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const StepStats one = player.step(true);
    glFinish();
    st.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    bytes += one.bytes_uploaded;
    calls += one.upload_calls;
    apply_ms += one.apply_ms;
    upload_ms += one.upload_ms;
    ++steps;
  }
  storageCounters(st, s);
  st.counters["bytes_per_step"] = double(bytes) / double(steps);
  st.counters["upload_calls_per_step"] = double(calls) / double(steps);
  st.counters["apply_ms"] = apply_ms / double(steps);
  st.counters["upload_ms"] = upload_ms / double(steps);
  if (wraps > 0) st.counters["wrap_ms"] = wrap_ms / double(wraps);
  // Seeking back: one frame (reverse steps), to frame 1 (reverse steps or a rebuild,
  // whichever sends less), and the rebuild from LLO1 (a whole upload) for scale.
  auto timed = [](auto&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    glFinish();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  player.seek(player.frames());
  st.counters["step_back_ms"] = timed([&] { player.seek(player.frames() - 1); });
  player.seek(player.frames());
  st.counters["seek_back_ms"] = timed([&] { player.seek(1); });
  st.counters["seek_back_stepped"] = player.lastSeekStepped() ? 1 : 0;
  player.seek(player.frames());
  st.counters["rebuild_ms"] = timed([&] { player.rebuild(1); });
}

// The naive players' whole-cube texture.
gl::Texture cubeTexture(int e) {
  glCtx();
  gl::Texture tex = gl::createTexture(GL_TEXTURE_3D);
  glTextureStorage3D(tex.get(), 1, GL_R8, e, e, e);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  return tex;
}

// One step of the naive player: the whole frame re-uploaded as one 3D texture.
void BM_NaiveStep(benchmark::State& st, const std::string& spec) {
  Series& s = series(spec);
  const int e = s.s.first.treeEdge();
  gl::Texture tex = cubeTexture(e);
  size_t k = 0;
  for (auto _ : st) {
    glTextureSubImage3D(tex.get(), 0, 0, 0, 0, e, e, e, GL_RED, GL_UNSIGNED_BYTE, s.dense[k].data());
    glFinish();
    k = (k + 1) % s.dense.size();
  }
  st.counters["bytes_per_step"] = double(size_t(e) * size_t(e) * size_t(e));
}

// The naive player that stores LLOk rather than raw frames: decode + upload each step.
void BM_NaiveDecodeStep(benchmark::State& st, const std::string& spec) {
  Series& s = series(spec);
  const int e = s.s.first.treeEdge();
  gl::Texture tex = cubeTexture(e);
  std::vector<uint8_t> samples, labels;
  size_t k = 0;
  for (auto _ : st) {
    s.llos[k].decodeCube(samples, labels);
    glTextureSubImage3D(tex.get(), 0, 0, 0, 0, e, e, e, GL_RED, GL_UNSIGNED_BYTE, samples.data());
    glFinish();
    k = (k + 1) % s.llos.size();
  }
  st.counters["bytes_per_step"] = double(size_t(e) * size_t(e) * size_t(e));
}

void registerAll() {
  std::vector<std::string> specs = {"bolus:128:64", "bolus:256:32"};
  const std::string d = MICROSIM_NIBABEL_DATA;
  for (const char* f : {"/example4d.nii.gz", "/functional.nii"})
    if (std::filesystem::exists(d + f)) specs.push_back(d + f);
  for (const std::string& sp : specs) {
    const std::string label = std::filesystem::path(sp).filename().string();
    benchmark::RegisterBenchmark(("BM_DlloStep/" + label).c_str(), BM_DlloStep, sp, AtlasBorders::kCopied, Proxies::kRegions)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime();
    benchmark::RegisterBenchmark(("BM_DlloStepBorderless/" + label).c_str(), BM_DlloStep, sp, AtlasBorders::kNone, Proxies::kRegions)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime();
    benchmark::RegisterBenchmark(("BM_DlloStepDense/" + label).c_str(), BM_DlloStep, sp, AtlasBorders::kCopied, Proxies::kDense)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime();
    benchmark::RegisterBenchmark(("BM_NaiveStep/" + label).c_str(), BM_NaiveStep, sp)->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("BM_NaiveDecodeStep/" + label).c_str(), BM_NaiveDecodeStep, sp)->Unit(benchmark::kMillisecond)->UseRealTime();
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  registerAll();
  benchmark::AddCustomContext("gl", glCtx().describe());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
