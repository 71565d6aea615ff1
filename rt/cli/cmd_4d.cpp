// microsim encode4d / decode4d / play: 4D scans through the Dynamic LLO.

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <thread>

#include "render/dllo_player.h"
#include "render/gl_util.h"
#include "rt/cli/cli_common.h"
#include "rt/cli/progress.h"
#include "rt/periodic.h"
#include "rt/sim/view_setup.h"
#include "scene/dllo_encode.h"
#include "scene/error.h"
#include "scene/nifti_io.h"

namespace microsim::cli {
namespace {

double mean(const std::vector<double>& v) { return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); }

struct Encode4dArgs {
  std::string input, out, window;
  LloParams params;
  int tolerance = 0;
  bool json = false, quiet = false;
};

struct PlayArgs {
  std::string input;
  ViewArgs view;
  double fps = 0.0;
  bool loop = false, headless = false, json = false;
  int frames = 0;
};

}  // namespace

void addFourDCommands(CLI::App& app, Runner& run) {
  auto e = std::make_shared<Encode4dArgs>();
  CLI::App* c = app.add_subcommand("encode4d", "encode a 4D scan as LLO1 + dLLO2..dLLON (.dllo)");
  c->add_option("IN", e->input, "4D NIfTI, a folder of 3D NIfTI volumes, or bolus:SIZE:STEPS")->required();
  c->add_option("-o,--output", e->out, "output .dllo")->required();
  c->add_option("--min-edge", e->params.min_edge, "minimum leaf edge 2^l [voxels] (default 8)");
  c->add_option("--variance", e->params.variance, "ν for mean leaves (default 0)");
  c->add_option("--threshold", e->params.threshold, "white threshold (default 0)");
  c->add_option("--tolerance", e->tolerance, "τ: leaves whose samples differ by at most τ are unchanged (default 0)");
  c->add_option("--window", e->window, "intensity window LO,HI for every frame");
  c->add_flag("--json", e->json, "print statistics as JSON");
  c->add_flag("--quiet", e->quiet, "no progress line");
  c->callback([&run, e] {
    run = [e] {
      IntensityWindow w;
      const IntensityWindow* wp = nullptr;
      if (!e->window.empty()) {
        w = parseWindow(e->window, "--window");
        wp = &w;
      }
      Progress progress("encode4d " + e->input, 0, "frames", progressMode(e->quiet, e->json));
      progress.update(0, "reading the frames");
      const Volume4D v = loadVolume4D(e->input, wp);
      progress.setTotal(v.count);
      Encode4dStats st;
      const auto t0 = std::chrono::steady_clock::now();
      const DlloSeries s = encode4d(v, e->params, e->tolerance, &st, [&](int done) {
        progress.update(done, done == v.count ? "writing" : "encoding and differencing");
      });
      const double ms = msSince(t0);
      writeDllo(e->out, s);
      progress.finish(v.count, "written to " + e->out);
      std::vector<double> changed(st.changed_octants.begin(), st.changed_octants.end());
      nlohmann::json j = {{"input", e->input},          {"output", e->out},
                          {"frames", s.frames()},       {"llo_bytes_total", st.llo_bytes_total},
                          {"dllo_bytes", st.dllo_bytes}, {"raw_bytes", st.raw_bytes},
                          {"changed_octants_per_frame", st.changed_octants},
                          {"changed_octants_mean", mean(changed)},
                          {"encode_ms", ms},            {"frame_seconds", s.frame_seconds}};
      if (e->json) std::printf("%s\n", j.dump().c_str());
      else
        std::printf("%s: %d frames; LLO1 + dLLOs %zu bytes vs all LLOs %zu, raw %zu; %.1f changed octants per frame; %.0f ms\n",
                    e->out.c_str(), s.frames(), st.dllo_bytes, st.llo_bytes_total, st.raw_bytes, mean(changed), ms);
      return kExitOk;
    };
  });

  auto din = std::make_shared<std::string>(), dout = std::make_shared<std::string>();
  auto dframe = std::make_shared<int>(1);
  CLI::App* d = app.add_subcommand("decode4d", "reconstruct frame K of a .dllo as NIfTI");
  d->add_option("IN", *din, "input .dllo")->required();
  d->add_option("--frame", *dframe, "frame number, 1-based")->required();
  d->add_option("-o,--output", *dout, "output .nii or .nii.gz")->required();
  d->callback([&run, din, dout, dframe] {
    run = [din, dout, dframe] {
      const DlloSeries s = loadDllo(*din);
      writeNifti(*dout, frameLlo(s, *dframe).decode());
      return kExitOk;
    };
  });

  auto p = std::make_shared<PlayArgs>();
  CLI::App* pl = app.add_subcommand("play", "play a .dllo: each step applies one dLLO and uploads only changed bricks");
  pl->add_option("IN", p->input, "input .dllo")->required();
  pl->add_option("--fps", p->fps, "frames per second (default: the scan's rate, else 10)");
  pl->add_flag("--loop", p->loop, "start again after the last frame");
  pl->add_flag("--headless", p->headless, "no window (EGL offscreen)");
  pl->add_option("--frames", p->frames, "stop after N steps (default: one pass, or forever with --loop in a window)");
  addViewOptions(pl, p->view);
  pl->add_flag("--json", p->json, "print playback statistics as JSON");
  pl->footer("Keys in the window: space pause, right/left step, home first frame, L loop, Esc quit.");
  pl->callback([&run, p] {
    run = [p] {
      const DlloSeries s = loadDllo(p->input);
      const TransferFunction tf = makeTransferFunction(p->view);
      const Camera cam = makeCamera(p->view, s.first.meta());
      const double step_mm = stepMm(p->view, s.first.meta());
      std::unique_ptr<GlContext> ctx =
          p->headless ? GlContext::createHeadless() : GlContext::createWindow(cam.width, cam.height, "microsim play: " + p->input);
      FrameTarget target(cam.width, cam.height);
      DlloPlayer player(s, tf, atlasBorders(p->view.atlas_borders, "--atlas-borders"));
      player.renderer().setLighting(makeLighting(p->view));
      const double fps = p->fps > 0 ? p->fps : (s.frame_seconds > 0 ? 1.0 / s.frame_seconds : 10.0);
      const int steps = p->frames > 0 ? p->frames : (p->loop && !p->headless ? -1 : s.frames() - 1);
      std::vector<double> apply_ms, frame_ms, bytes, bricks, calls;
      PeriodicClock clock(int64_t(1e9 / fps));
      clock.start(monotonicNs());
      bool paused = false;
      bool loop = p->loop;
      for (int i = 0; steps < 0 || i < steps;) {
        const auto t0 = std::chrono::steady_clock::now();
        StepStats st;
        bool advanced = false;
        if (!p->headless) {
          using Key = GlContext::Key;
          if (!ctx->pollEvents() || ctx->keyDown(Key::kEscape)) break;
          static bool space_was = false, right_was = false, left_was = false, l_was = false;
          const bool space = ctx->keyDown(Key::kSpace), right = ctx->keyDown(Key::kRight), left = ctx->keyDown(Key::kLeft),
                     l = ctx->keyDown(Key::kL);
          if (space && !space_was) paused = !paused;
          if (l && !l_was) loop = !loop;
          if (right && !right_was) { st = player.step(loop); advanced = true; }
          if (left && !left_was && player.frame() > 1) { st = player.seek(player.frame() - 1); advanced = true; }
          if (ctx->keyDown(Key::kHome)) { st = player.seek(1); advanced = true; }
          space_was = space; right_was = right; left_was = left; l_was = l;
        }
        if (!paused && !advanced) {
          if (!loop && player.frame() >= player.frames() && p->headless) break;
          st = player.step(loop);
          advanced = true;
          ++i;
        }
        player.draw(cam, step_mm, target);
        if (!p->headless) {
          target.resolve();
          const GlContext::Tile tile{target.resultFramebuffer(), {cam.width, cam.height}, {0, 0}};
          ctx->present(std::span(&tile, 1));
          ctx->setTitle("microsim play: frame " + std::to_string(player.frame()) + "/" + std::to_string(player.frames()) +
                        (paused ? " (paused)" : ""));
        }
        gl::finish();
        if (advanced) {
          apply_ms.push_back(st.apply_ms);
          bytes.push_back(double(st.bytes_uploaded));
          bricks.push_back(double(st.bricks_uploaded));
          calls.push_back(double(st.upload_calls));
          frame_ms.push_back(msSince(t0));
        }
        (void)clock.waitNext();
      }
      const int e3 = s.first.treeEdge();
      const size_t full = size_t(e3) * size_t(e3) * size_t(e3) * (s.first.meta().has_labels ? 2 : 1);
      nlohmann::json j = {{"frames_played", frame_ms.size()},
                          {"frames", s.frames()},
                          {"bricks_uploaded_per_frame", mean(bricks)},
                          {"bytes_uploaded_per_frame", mean(bytes)},
                          {"upload_calls_per_frame", mean(calls)},
                          {"full_upload_bytes", full},
                          {"apply_ms", {{"mean", mean(apply_ms)}, {"p99", percentile(apply_ms, 0.99)}}},
                          {"frame_ms", {{"p50", percentile(frame_ms, 0.5)}, {"p99", percentile(frame_ms, 0.99)}}},
                          {"fps_target", fps},
                          {"gl", ctx->describe()}};
      if (p->json) std::printf("%s\n", j.dump().c_str());
      else
        std::printf("played %zu steps: %.0f bytes uploaded per step (full frame %zu), apply %.2f ms, frame p50 %.1f ms\n",
                    frame_ms.size(), mean(bytes), full, mean(apply_ms), percentile(frame_ms, 0.5));
      return kExitOk;
    };
  });
}

}  // namespace microsim::cli
