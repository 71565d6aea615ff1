// microsim render: one picture of a volume through the octant renderer (or the CPU
// reference, or the naive full-volume ray marcher).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "render/gl_util.h"
#include "render/octant_renderer.h"
#include "render/reference_renderer.h"
#include "rt/cli/cli_common.h"
#include "rt/sim/view_setup.h"
#include "scene/cutting.h"
#include "scene/error.h"

namespace microsim::cli {
namespace {

struct RenderArgs {
  VolumeArgs vol;
  LloParams params;
  ViewArgs view;
  std::string out;
  std::vector<std::string> cuts;
  std::string instrument;  // name@X,Y,Z[,R] tip position in mm, shaft towards the eye
  bool reference = false, naive = false, json = false, window = false;
  int frames = 5;
  std::string proxies = "auto";
  std::string classification;  // "": the renderer's own (pre for dense and the reference, post otherwise)
  int region_edge = 0;  // the kind's default
  double texture_budget_mb = 0.0;  // 0: kDefaultTextureBudget
  std::string lod = "on";
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

void addRenderCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* c = app.add_subcommand("render", "draw a volume to a PNG with the octant texture renderer");
  a->vol.add(c);
  c->add_option("-o,--output", a->out, "output PNG")->required();
  addViewOptions(c, a->view);
  c->add_option("--cut", a->cuts, "remove tissue in a sphere X,Y,Z,R [mm] before drawing (repeatable)");
  c->add_option("--instrument", a->instrument, "draw an instrument: probe|sucker|scalpel|forceps|needle@X,Y,Z,R [mm]");
  c->add_flag("--reference", a->reference, "draw with the CPU reference ray caster");
  c->add_flag("--naive", a->naive, "draw with the naive full-volume GL ray marcher (benchmark baseline)");
  c->add_option("--frames", a->frames, "frames to time for ms_per_frame (default 5)");
  c->add_option("--proxies", a->proxies,
                "octant renderer proxies: auto (default: dense where the scan fits the texture budget), dense (the scan "
                "as one texture, rays bounded by the visible blocks), regions (region cubes over the brick atlas) or "
                "leaves (one per leaf, as the paper); with --reference, lit views differentiate the field as that renderer does")
      ->check(CLI::IsMember({"auto", "dense", "regions", "leaves"}));
  c->add_option("--region-edge", a->region_edge,
                "region proxy edge (regions, default 64) or ray-bound block edge (dense, default 16) in voxels, a power "
                "of two")
      ->check(CLI::PositiveNumber);
  c->add_option("--classification", a->classification,
                "pre (pre-integrated segments, the default for the dense renderer and the reference) or post (each "
                "sample classified alone; the atlas renderers and the naive one by default)")
      ->check(CLI::IsMember({"pre", "post"}));
  addTextureBudgetOption(c, a->texture_budget_mb);
  c->add_option("--lod", a->lod,
                "level of detail, dense renderer: on (default: each ray samples the mip level its pixel's footprint and "
                "the scan's detail allow) or off (every ray samples full detail)")
      ->check(CLI::IsMember({"on", "off"}));
  c->add_option("--min-edge", a->params.min_edge, "LLO minimum leaf edge when encoding (default 8)");
  c->add_option("--variance", a->params.variance, "LLO ν when encoding (default 0)");
  c->add_option("--threshold", a->params.threshold, "LLO white threshold when encoding (default 0)");
  c->add_flag("--json", a->json, "print frame statistics as JSON");
  c->callback([&run, a] {
    run = [a] {
      const TransferFunction tf = makeTransferFunction(a->view);
      const Lighting light = makeLighting(a->view);
      Llo llo = loadOrEncode(a->vol, a->params, 1024 + 64 * a->cuts.size(), 512 + 64 * a->cuts.size());
      const Camera cam = makeCamera(a->view, llo.meta());
      const double step = stepMm(a->view, llo.meta());
      const TissueTable tissues;
      RemovalCounts removed;
      for (const std::string& s : a->cuts) {
        const TumourSpec sp = parseSphere(s, "--cut");
        CutRecord r;
        for (int k = 0; k < 3; ++k) r.centre_mm[k] = float(sp.centre_mm[k]);
        r.radius_mm = float(sp.radius_mm);
        r.dt_s = 0.0f;  // remove everything inside
        if (carveSphere(llo, tissues, r, removed) != EditStatus::kOk)
          throw std::runtime_error("--cut " + s + ": the LLO's spare pools ran out");
      }
      Mesh mesh;
      std::vector<Instrument> instruments;
      if (!a->instrument.empty()) {
        const size_t at = a->instrument.find('@');
        if (at == std::string::npos) throw InputError("--instrument", "expected NAME@X,Y,Z,R");
        const TumourSpec sp = parseSphere(a->instrument.substr(at + 1), "--instrument");
        mesh = makeInstrumentMesh(instrumentKindFromName(a->instrument.substr(0, at)), sp.radius_mm);
        instruments.push_back({&mesh, instrumentPose(sp.centre_mm, cam.eye - sp.centre_mm), {0.75f, 0.78f, 0.82f}});
      }
      nlohmann::json j;
      Image img;
      if (a->reference) {
        const auto t0 = std::chrono::steady_clock::now();
        const Classification cl = a->classification == "post" ? Classification::kPost : Classification::kPre;
        // Lit, it differentiates the field as the renderer --proxies names does.
        const GradientStencil stencil = a->proxies == "leaves" || a->proxies == "regions"
                                            ? GradientStencil::kTetrahedral
                                            : GradientStencil::kCentral;
        img = ReferenceRenderer(llo).render(cam, tf, instruments, step, light, cl, stencil);
        j["ms_per_frame"] = msSince(t0);
        j["renderer"] = "reference";
        j["classification"] = classificationName(cl);
      } else {
        auto ctx = GlContext::createHeadless();
        FrameTarget target(cam.width, cam.height);
        std::vector<double> times;
        if (a->naive) {
          NaiveRenderer r(llo);
          r.setTransferFunction(tf);
          r.setLighting(light);
          if (a->classification == "pre") r.setClassification(Classification::kPre);
          for (int f = 0; f < std::max(1, a->frames) + 1; ++f) {
            const auto t0 = std::chrono::steady_clock::now();
            r.draw(cam, instruments, step, target);
            gl::finish();
            if (f > 0) times.push_back(msSince(t0));  // frame 0 warms up shaders and caches
          }
          j["renderer"] = "naive";
          j["classification"] = classificationName(r.classification());
          j["octants_drawn"] = 1;
          j["bricks_resident"] = 0;
          j["texture_bytes"] = r.textureBytes();
        } else {
          if ((a->region_edge & (a->region_edge - 1)) != 0)
            throw InputError("--region-edge", std::to_string(a->region_edge) + " is not a power of two");
          const Proxies kind = a->proxies == "leaves"    ? Proxies::kLeaves
                               : a->proxies == "regions" ? Proxies::kRegions
                               : a->proxies == "dense"   ? Proxies::kDense
                                                         : Proxies::kAuto;
          const size_t budget =
              a->texture_budget_mb > 0 ? size_t(a->texture_budget_mb * 1048576.0) : kDefaultTextureBudget;
          std::unique_ptr<OctantRenderer> made;
          try {
            made = std::make_unique<OctantRenderer>(llo, kind, a->region_edge,
                                                    atlasBorders(a->view.atlas_borders, "--atlas-borders"), budget);
          } catch (const GlError& e) {
            if (std::string(e.what()).find("texture budget") == std::string::npos) throw;
            throw InputError("--texture-budget", e.what());
          }
          OctantRenderer& r = *made;
          r.setLevelOfDetail(a->lod == "on");
          r.setTransferFunction(llo, tf);
          r.setLighting(light);
          if (!a->classification.empty()) {
            if (a->classification == "pre" && r.proxies() != Proxies::kDense)
              throw InputError("--classification", "pre needs the dense renderer (--proxies dense or auto)");
            r.setClassification(a->classification == "pre" ? Classification::kPre : Classification::kPost);
          }
          // A paged atlas first settles: the bricks the view's rays reach go up.
          const int settle = r.paged() ? r.drawSettled(llo, cam, instruments, step, target) : 0;
          for (int f = 0; f < std::max(1, a->frames) + 1; ++f) {
            const auto t0 = std::chrono::steady_clock::now();
            r.draw(llo, cam, instruments, step, target);
            gl::finish();
            if (f > 0) times.push_back(msSince(t0));
          }
          j["renderer"] = "octant";
          j["texture_budget_bytes"] = r.textureBudget();
          j["paged"] = r.paged();
          if (r.paged()) {
            j["settle_draws"] = settle;
            j["bricks_missing"] = r.bricksMissing();
            j["bricks_paged_in"] = r.bricksPagedIn();
            j["bricks_evicted"] = r.bricksEvicted();
            if (!a->json && r.bricksMissing() > 0)
              std::fprintf(stderr,
                           "warning: the view reaches more bricks than the %.0f MB texture budget holds: %zu are drawn "
                           "as their means\n",
                           double(budget) / 1048576.0, r.bricksMissing());
          }
          j["proxies"] = proxiesName(r.proxies());
          j["classification"] = classificationName(r.classification());
          if (r.proxies() != Proxies::kDense) j["atlas_borders"] = a->view.atlas_borders;
          if (r.proxies() != Proxies::kLeaves) j["region_edge"] = r.regionEdge();
          j["lod"] = {{"on", r.levelOfDetail()},
                      {"levels", r.levelsHeld()},
                      {"detail_level", r.detailLevel()},
                      {"max_level_drawn", r.maxLevelDrawn()}};
          j["octants_drawn"] = r.octantsDrawn();
          j["bricks_resident"] = r.bricksResident();
          j["texture_bytes"] = r.textureBytes();
        }
        j["ms_per_frame"] = median(times);
        j["gl"] = ctx->describe();
        img = target.read();
      }
      writePng(a->out, img);
      j["dense_bytes"] = NaiveRenderer::denseBytes(llo);  // the scan's own extent
      j["output"] = a->out;
      j["step_mm"] = step;
      j["shading"] = light.on;
      j["light"] = light.coaxial ? std::string("coaxial") : a->view.light;
      if (a->json) std::printf("%s\n", j.dump().c_str());
      else std::printf("%s: %s renderer, %.1f ms per frame\n", a->out.c_str(), j["renderer"].get<std::string>().c_str(),
                       j["ms_per_frame"].get<double>());
      return kExitOk;
    };
  });
}

}  // namespace microsim::cli
