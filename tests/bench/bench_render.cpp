// 512x512 frames of the real head scan (ch2) through the octant renderer against
// the naive renderer (the whole scan as one 3D texture, every sample ray-marched), in the
// same program, same camera, transfer function and step. Counters: PSNR of each
// against the other's picture, octants drawn, resident texture bytes.
// Run: build/tests/bench/bench_render [--benchmark_min_time=2]
// Headless EGL: llvmpipe without a GPU, the GPU's driver where one is present.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "render/gl_util.h"
#include "render/octant_renderer.h"
#include "render/preintegration.h"
#include "rt/sim/view_setup.h"
#include "scene/llo_encode.h"
#include "scene/nifti_io.h"
#include "scene/phantom.h"
#include "tests/fine_head.h"

namespace {
using namespace microsim;

struct World {
  std::unique_ptr<GlContext> ctx = GlContext::createHeadless();
  Volume head = std::filesystem::exists(MICROSIM_CH2) ? readNifti(MICROSIM_CH2) : makeCraniotomyPhantom(256);
  Llo llo = encodeLlo(head, {8, 0.0, 0});
  Llo llo16 = encodeLlo(head, {16, 0.0, 0});
  Camera cam = [this] {
    ViewArgs a;
    a.azimuth_deg = 200;
    a.elevation_deg = 20;
    a.size = "512x512";
    return makeCamera(a, llo.meta());
  }();
  FrameTarget target{512, 512};
  OctantRenderer dense{llo};  // the default (the scan fits): dense, rays bounded by blocks of 8 voxels
  OctantRenderer dense16{llo, Proxies::kDense, 16};
  OctantRenderer dense32{llo, Proxies::kDense, 32};
  OctantRenderer regions{llo, Proxies::kRegions};  // region proxies of 64 voxels over the atlas
  OctantRenderer regions32{llo, Proxies::kRegions, 32};
  OctantRenderer leaves{llo, Proxies::kLeaves};
  OctantRenderer leaves16{llo16, Proxies::kLeaves};
  OctantRenderer borderless{llo, Proxies::kRegions, OctantRenderer::kDefaultRegionEdge, AtlasBorders::kNone};
  NaiveRenderer naive{llo};
  TransferFunction tf[2] = {TransferFunction::load(std::string(MICROSIM_SOURCE_DIR) + "/config/tf/default.json"),
                            TransferFunction::load(std::string(MICROSIM_SOURCE_DIR) + "/config/tf/opaque.json")};
};
World& world() {
  static World w;
  return w;
}

// Renderer 0: regions of 64 voxels; 1: regions of 32; 2: leaves (8^3 bricks); 3: leaves
// of the 16^3-brick LLO; 4: regions of 64 over a borderless atlas; 5: dense, blocks of 8
// (the default); 6: dense, blocks of 16; 7: dense, blocks of 32.
OctantRenderer& renderer(World& w, int k) {
  OctantRenderer* r[] = {&w.regions, &w.regions32, &w.leaves, &w.leaves16, &w.borderless, &w.dense, &w.dense16, &w.dense32};
  return *r[k];
}
const Llo& lloOf(World& w, int k) { return k == 3 ? w.llo16 : w.llo; }

Image drawOctant(World& w, int tf, int k = 0) {
  OctantRenderer& r = renderer(w, k);
  if (r.proxies() == Proxies::kDense) r.setClassification(Classification::kPost);  // as the naive baseline
  const Llo& llo = lloOf(w, k);
  r.setTransferFunction(llo, w.tf[tf]);
  r.draw(llo, w.cam, {}, 1.0, w.target);
  return w.target.read();
}
Image drawNaive(World& w, int tf, bool ert) {
  w.naive.setTransferFunction(w.tf[tf]);
  w.naive.setEarlyTermination(ert);
  w.naive.draw(w.cam, {}, 1.0, w.target);
  return w.target.read();
}

// Args: transfer function (0 translucent default, 1 opaque), renderer (see renderer()).
void BM_OctantFrame(benchmark::State& s) {
  World& w = world();
  const int tf = int(s.range(0)), k = int(s.range(1));
  OctantRenderer& r = renderer(w, k);
  const Llo& llo = lloOf(w, k);
  const Image ref = drawNaive(w, tf, false);
  const Image mine = drawOctant(w, tf, k);
  for (auto _ : s) {
    r.draw(llo, w.cam, {}, 1.0, w.target);
    glFinish();
  }
  s.counters["psnr_vs_naive_db"] = psnr(mine, ref);
  s.counters["octants_drawn"] = double(r.octantsDrawn());
  s.counters["texture_bytes"] = double(r.textureBytes());
  s.counters["brick_bytes"] = double(r.bricksResident() * r.bytesPerBrick());  // the slots in use
  s.counters["dense_bytes"] = double(NaiveRenderer::denseBytes(llo));
  s.counters["fps"] = benchmark::Counter(double(s.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OctantFrame)->ArgsProduct({{0, 1}, {0, 1, 2, 3, 4, 5, 6, 7}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg 1: early ray termination (0 off: the plain baseline; 1 on: a stronger one).
void BM_NaiveFrame(benchmark::State& s) {
  World& w = world();
  const int tf = int(s.range(0));
  const Image img = drawNaive(w, tf, s.range(1) != 0);
  for (auto _ : s) {
    w.naive.draw(w.cam, {}, 1.0, w.target);
    glFinish();
  }
  s.counters["psnr_vs_octant_db"] = psnr(img, drawOctant(w, tf, 5));
  s.counters["texture_bytes"] = double(w.naive.textureBytes());
  s.counters["fps"] = benchmark::Counter(double(s.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NaiveFrame)->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

// What pre-integrated classification costs, like against like. Args: transfer function
// (0 translucent, 1 opaque), classification (0 post, 1 pre), renderer (0 dense, the
// default; 1 naive with early termination). Counter: PSNR against the other renderer's
// picture, classified alike.
void BM_ClassifiedFrame(benchmark::State& s) {
  World& w = world();
  const int tf = int(s.range(0));
  const Classification cl = s.range(1) != 0 ? Classification::kPre : Classification::kPost;
  const bool naive = s.range(2) != 0;
  w.dense.setTransferFunction(w.llo, w.tf[tf]);
  w.dense.setClassification(cl);
  w.naive.setTransferFunction(w.tf[tf]);
  w.naive.setEarlyTermination(true);
  w.naive.setClassification(cl);
  auto draw = [&](bool n) {
    if (n) w.naive.draw(w.cam, {}, 1.0, w.target);
    else w.dense.draw(w.llo, w.cam, {}, 1.0, w.target);
  };
  draw(!naive);
  const Image other = w.target.read();
  draw(naive);
  const Image mine = w.target.read();
  for (auto _ : s) {
    draw(naive);
    glFinish();
  }
  s.counters["psnr_vs_other_db"] = psnr(mine, other);
  s.counters["fps"] = benchmark::Counter(double(s.iterations()), benchmark::Counter::kIsRate);
  w.naive.setClassification(Classification::kPost);
}
BENCHMARK(BM_ClassifiedFrame)->ArgsProduct({{0, 1}, {0, 1}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Building the pre-integration table on the CPU (a transfer function or step change):
// the craniotomy's microscope transfer function with the scenario's labels styled.
void BM_PreintegrationTable(benchmark::State& s) {
  const TransferFunction tf = TransferFunction::load(std::string(MICROSIM_SOURCE_DIR) + "/config/tf/opaque.json");
  int rows = 0;
  for (auto _ : s) {
    const PreintegrationTable t(tf, 1.0, true);
    rows = t.rows();
    benchmark::DoNotOptimize(t.data().data());
  }
  s.counters["rows"] = rows;
}
BENCHMARK(BM_PreintegrationTable)->Unit(benchmark::kMillisecond);

// What lighting costs. Args: transfer function (0 translucent, 1 opaque), lighting (0
// off, 1 the coaxial light), renderer (0 the default octant renderer (dense), 1 the naive one
// with early termination). Counter: PSNR against the other renderer's picture, lit alike.
void BM_LitFrame(benchmark::State& s) {
  World& w = world();
  const int tf = int(s.range(0));
  Lighting light;
  light.on = s.range(1) != 0;
  const bool naive = s.range(2) != 0;
  w.dense.setTransferFunction(w.llo, w.tf[tf]);
  w.dense.setClassification(Classification::kPost);  // as the naive baseline (BM_ClassifiedFrame has pre)
  w.dense.setLighting(light);
  w.naive.setTransferFunction(w.tf[tf]);
  w.naive.setEarlyTermination(true);
  w.naive.setLighting(light);
  auto draw = [&] {
    if (naive) w.naive.draw(w.cam, {}, 1.0, w.target);
    else w.dense.draw(w.llo, w.cam, {}, 1.0, w.target);
  };
  draw();
  const Image mine = w.target.read();
  if (naive) w.dense.draw(w.llo, w.cam, {}, 1.0, w.target);
  else w.naive.draw(w.cam, {}, 1.0, w.target);
  const Image other = w.target.read();
  for (auto _ : s) {
    draw();
    glFinish();
  }
  s.counters["psnr_vs_other_db"] = psnr(mine, other);
  s.counters["fps"] = benchmark::Counter(double(s.iterations()), benchmark::Counter::kIsRate);
  w.dense.setLighting({});  // the other benchmarks draw unlit
  w.naive.setLighting({});
}
BENCHMARK(BM_LitFrame)->ArgsProduct({{0, 1}, {0, 1}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Issue 17's scan larger than the texture budget: ch2 resampled to 512^3 (0.42 mm,
// trilinear with noise, as the test makes it), the microscope's close-up at 512x512.
// Arg 0: a paged atlas under a quarter of the scan's bytes, settled first; 1: the same
// atlas holding every brick (the baseline, 4x the texture); 2: the paged atlas moving
// round the head a degree a frame, so that every frame sends bricks. Made on first use
// (about 10 s).
struct FineWorld {
  Llo llo = [] {
    const Volume ch2 = readNifti(MICROSIM_CH2);
    return encodeLlo(test::resampled(ch2, glm::ivec3(512), 217.0 / 512.0, 2), {8, 0.0, 0});
  }();
  size_t budget = size_t(512) * 512 * 512 / 4;
  OctantRenderer paged{llo, Proxies::kAuto, 0, AtlasBorders::kCopied, budget};
  OctantRenderer whole{llo, Proxies::kRegions};
  FrameTarget target{512, 512};
  Camera at(double az) const {
    ViewArgs a;
    a.azimuth_deg = az;
    a.elevation_deg = 70;
    a.distance_mm = 150;
    a.fov_deg = 15;
    a.size = "512x512";
    return makeCamera(a, llo.meta());
  }
};
void BM_PagedFrame(benchmark::State& s) {
  if (!std::filesystem::exists(MICROSIM_CH2)) {
    s.SkipWithError("no ch2 (mricron-data)");
    return;
  }
  World& w = world();
  static FineWorld f;
  const int k = int(s.range(0));
  OctantRenderer& r = k == 1 ? f.whole : f.paged;
  r.setTransferFunction(f.llo, w.tf[1]);
  const double step = f.llo.meta().spacing_mm.x;
  double az = 20.0;
  const int settle = r.drawSettled(f.llo, f.at(az), {}, step, f.target);
  const size_t in0 = r.bricksPagedIn();
  for (auto _ : s) {
    if (k == 2) az += 1.0;
    r.beginFrame();
    r.draw(f.llo, f.at(az), {}, step, f.target);
    gl::finish();
  }
  s.counters["texture_mb"] = double(r.textureBytes()) / 1048576.0;
  s.counters["resident_bricks"] = double(r.bricksResident());
  s.counters["settle_draws"] = settle;
  s.counters["bricks_per_frame"] = double(r.bricksPagedIn() - in0) / double(s.iterations());
  s.counters["missing_last"] = double(r.bricksMissing());
  s.counters["paged"] = r.paged() ? 1 : 0;
}
BENCHMARK(BM_PagedFrame)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Level of detail (render/level_of_detail.h): the whole head at 512x512 (World's view),
// ch2 against ch2 resampled to 0.5 mm (8x the voxels; trilinear plus noise of +-2, as
// the tests make it), each pre-integrated as the dense renderer draws by default.
// Args: transfer function (0 translucent, 1 opaque); scan (0 ch2, 1 the 0.5 mm scan
// with level of detail, the default; 2 the 0.5 mm scan at full detail); lighting (0
// off, 1 on). Counters: PSNR against the same scan's full-detail picture, and the
// coarsest level the view samples.
struct LodWorld {
  Llo fine = [] {
    const Volume ch2 = readNifti(MICROSIM_CH2);
    return encodeLlo(test::resampled(ch2, ch2.dims * 2, 0.5, 2), {8, 0.0, 0});
  }();
  OctantRenderer ch2_renderer{world().llo}, fine_lod{fine}, fine_full{fine};
  LodWorld() { fine_full.setLevelOfDetail(false); }
};
void BM_LodFrame(benchmark::State& s) {
  if (!std::filesystem::exists(MICROSIM_CH2)) {
    s.SkipWithError("no ch2 (mricron-data)");
    return;
  }
  World& w = world();
  static LodWorld f;
  const int tf = int(s.range(0)), k = int(s.range(1));
  const bool lit = s.range(2) != 0;
  const Llo& llo = k == 0 ? w.llo : f.fine;
  OctantRenderer& r = k == 0 ? f.ch2_renderer : k == 1 ? f.fine_lod : f.fine_full;
  OctantRenderer& full = k == 0 ? f.ch2_renderer : f.fine_full;
  const double step = llo.meta().spacing_mm.x;
  ViewArgs a;
  a.azimuth_deg = 200;
  a.elevation_deg = 20;
  a.size = "512x512";
  const Camera cam = makeCamera(a, llo.meta());
  Lighting light;
  light.on = lit;
  for (OctantRenderer* x : {&r, &full}) {
    x->setTransferFunction(llo, w.tf[tf]);
    x->setLighting(light);
  }
  full.draw(llo, cam, {}, step, w.target);
  const Image want = w.target.read();
  r.draw(llo, cam, {}, step, w.target);
  const Image got = w.target.read();
  for (auto _ : s) {
    r.draw(llo, cam, {}, step, w.target);
    gl::finish();
  }
  s.counters["psnr_vs_full_detail_db"] = psnr(got, want);
  s.counters["max_level"] = r.maxLevelDrawn();
  s.counters["detail_level"] = r.detailLevel();
  s.counters["texture_mb"] = double(r.textureBytes()) / 1048576.0;
}
BENCHMARK(BM_LodFrame)->ArgsProduct({{0, 1}, {0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::AddCustomContext("gl", world().ctx->describe());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
