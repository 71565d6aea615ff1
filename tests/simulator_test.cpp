#include <gtest/gtest.h>

#include <csignal>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "render/octant_renderer.h"
#include "rt/sim/view_setup.h"
#include "devices/gpio.h"
#include "devices/sim_probe.h"
#include "rt/record/session_file.h"
#include "rt/sim/replay.h"
#include "rt/sim/simulator.h"
#include "scene/error.h"
#include "scene/llo_encode.h"
#include "scene/phantom.h"
#include "scene/vessel.h"
#include "scene/volume_source.h"
#include "tests/gl_test_support.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

const std::string kConfig = std::string(MICROSIM_SOURCE_DIR) + "/config";

// A scenario on phantom:64 whose tissues offer no resistance, so that the tool goes
// exactly where the script puts it: the cuts are then known spheres.
struct GhostScenario {
  test::TempDir dir;
  std::string path;
  // On the skin's surface, so that the holes show from outside.
  std::vector<glm::dvec3> cuts = {{100, 100, 187}, {120, 110, 184}, {80, 95, 185}};
  double radius = 6.0;
  // `top`: more top-level scenario keys, each followed by a comma.
  explicit GhostScenario(const std::string& extra_fault = "", const std::string& waypoints = "",
                         const std::string& top = "", double tool_radius_mm = 6.0,
                         const std::string& volume = "phantom:64") {
    radius = tool_radius_mm;
    std::ofstream(dir.file("tissues.json")) << R"({"tissues": {
      "1": {"name": "skin", "stiffness_n_per_mm": 0.25}, "2": {"name": "skull", "stiffness_n_per_mm": 1.5},
      "3": {"name": "csf"}, "4": {"name": "brain", "stiffness_n_per_mm": 0.12},
      "5": {"name": "vessel", "stiffness_n_per_mm": 0.2, "bleed_velocity_mm_s": 150},
      "6": {"name": "tumour", "stiffness_n_per_mm": 0.18, "target": true}}})";
    // An ablator: the tip's sphere about the device goes at once, as `render --cut` does offline.
    std::ofstream(dir.file("instruments.json")) << R"({"instruments": {
      "ablator": {"law": "ablate", "look": "probe", "radius_mm": 6, "min_radius_mm": 1, "max_radius_mm": 10},
      "small_ablator": {"law": "ablate", "look": "sucker", "radius_mm": 3, "min_radius_mm": 1, "max_radius_mm": 10}}})";
    std::string wp = R"({"position_mm": [100, 100, 260]})";
    for (const glm::dvec3& c : cuts) {
      wp += ",{\"position_mm\": [" + std::to_string(c.x) + "," + std::to_string(c.y) + "," + std::to_string(c.z) +
            "], \"speed_mm_s\": 200}";
      wp += ",{\"position_mm\": [" + std::to_string(c.x) + "," + std::to_string(c.y) + "," + std::to_string(c.z) +
            "], \"cut\": true, \"dwell_s\": 0.25}";
    }
    // Out of every view, and a second's rest there: frames with nothing to redraw.
    wp += R"(,{"position_mm": [100, 100, 3000], "speed_mm_s": 5000, "dwell_s": 1.0})";
    std::ofstream(dir.file("probe.json")) << "{" << extra_fault << "\"waypoints\": [" << (waypoints.empty() ? wp : waypoints) << "]}";
    path = dir.file("ghost.json");
    std::ofstream(path) << "{" << top << R"("name": "ghost", "tissues": ")" << dir.file("tissues.json") << R"(", "tf": ")" << kConfig
                        << R"(/tf/opaque.json", "instruments": ")" << dir.file("instruments.json")
                        << R"(", "tool": {"kind": "ablator", "radius_mm": )" << radius
                        << R"(}, "spare_nodes": 8192, "spare_bricks": 4096,
      "variants": [{"volume": ")" << volume << R"(", "probe_script": ")"
                        << dir.file("probe.json") << R"(",
        "microscope": {"target_mm": [100, 100, 175], "elevation_deg": 80, "distance_mm": 120, "width": 96, "height": 96},
        "supervisor": {"azimuth_deg": 20, "elevation_deg": 60, "width": 160, "height": 160}}]})";
  }
};

// The panel (or the pedals) owns the lines it opens and drops them with the run: it
// gets a handle to a line the test keeps.
struct Handle final : GpioLine {
  std::shared_ptr<FakeGpioLine> line;
  explicit Handle(std::shared_ptr<FakeGpioLine> l) : line(std::move(l)) {}
  int get() noexcept override { return line->get(); }
  int set(int v) noexcept override { return line->set(v); }
};

// Whether a recording has an event of this kind (and detail, when given).
bool hasEvent(const std::vector<SessionEvent>& events, const std::string& kind, const std::string& detail = "") {
  for (const SessionEvent& e : events)
    if (std::string(e.kind) == kind && (detail.empty() || std::string(e.detail) == detail)) return true;
  return false;
}

SimOptions headless(const std::string& scenario) {
  SimOptions o;
  o.scenario = scenario;
  o.headless = true;
  o.realtime.enable = false;
  return o;
}

// The composite (docs/METRICS.md) on short scripted sessions an instructor would rank by
// hand, on phantom:128: its tumour is a 13 mm sphere at (136, 118, 142) mm, and a 2 mm
// branch of the vessel runs past it from (145, 110, 105) to (155, 125, 135). Each that
// cuts at all ablates its way in from above (skin, skull, CSF, and 10 mm of brain: the
// corridor's harm), then cuts where it is told, then leaves.
double scoredSession(const std::vector<glm::dvec3>& cuts, double radius_mm) {
  std::string wp = R"({"position_mm": [136, 118, 230]}, {"position_mm": [136, 118, 200], "speed_mm_s": 100})";
  if (!cuts.empty()) wp += R"(, {"position_mm": [136, 118, 155], "speed_mm_s": 25, "cut": true})";
  for (const glm::dvec3& c : cuts) {
    const std::string at = std::to_string(c.x) + "," + std::to_string(c.y) + "," + std::to_string(c.z);
    wp += ",{\"position_mm\": [" + at + "], \"speed_mm_s\": 100}";
    wp += ",{\"position_mm\": [" + at + "], \"cut\": true, \"dwell_s\": 0.1}";
  }
  wp += R"(,{"position_mm": [136, 118, 230], "speed_mm_s": 100, "dwell_s": 0.2})";
  GhostScenario g("", wp, "", radius_mm, "phantom:128");
  const SimResult r = runSimulation(headless(g.path));
  std::printf("  %zu cuts of %.0f mm: tumour %.0f mm3 (%.1f %%), healthy %.0f mm3, vessel %.0f mm3, contacts %u, blood %.2f mL, "
              "edits %llu\n",
              cuts.size(), radius_mm, r.metrics.tumour_removed_mm3, 100.0 * r.metrics.tumour_removed_fraction,
              r.metrics.healthy_removed_mm3, r.metrics.removed_mm3[kLabelVessel], r.metrics.critical_contacts,
              r.metrics.blood_loss_ml, (unsigned long long)r.edits_sent);
  return r.score.score;
}

TEST(Scoring, ScriptedSessionsRankAsAnInstructorWould) {
  test::glContext();
  const glm::dvec3 tumour(136, 118, 142);
  // A careful complete resection: a 4 mm tool over a lattice inside the tumour.
  std::vector<glm::dvec3> complete, partial;
  for (int x = -2; x <= 2; ++x)
    for (int y = -2; y <= 2; ++y)
      for (int z = -2; z <= 2; ++z) {
        const glm::dvec3 d(4.0 * x, 4.0 * y, 4.0 * z);
        if (glm::length(d) <= 9.0) complete.push_back(tumour + d);
        if (glm::length(d) <= 6.0) partial.push_back(tumour + d);  // the half nearest the centre
      }
  const double nothing = scoredSession({}, 4.0);
  // Fast: three 10 mm bites, the last one through the vessel's branch.
  const double fast = scoredSession({tumour + glm::dvec3(-4, 0, 4), tumour + glm::dvec3(4, -2, -2), {150, 118, 128}}, 10.0);
  const double careful_partial = scoredSession(partial, 4.0);
  const double careful_complete = scoredSession(complete, 4.0);
  EXPECT_EQ(nothing, 0.0) << "nothing done";
  EXPECT_LT(nothing, fast);
  EXPECT_LT(fast, careful_partial) << "a fast resection that cuts the vessel ranks below a careful partial one";
  EXPECT_LT(careful_partial, careful_complete);
  std::printf("scores: nothing %.1f, fast through the vessel %.1f, careful partial %.1f, careful complete %.1f\n", nothing,
              fast, careful_partial, careful_complete);
}

TEST(Simulator, ScriptedCutsLookLikeTheSameCutsAppliedOffline) {
  test::glContext();
  GhostScenario g;
  SimOptions o = headless(g.path);
  // The haptic thread alone on the last CPU (as --haptic-cpu N), where there are two.
  const std::vector<int> cpus = allowedCpus();
  if (cpus.size() >= 2) o.haptic_cpu = std::to_string(cpus.back());
  const SimResult res = runSimulation(o);
  ASSERT_EQ(res.edits_lost, 0u);
  ASSERT_GT(res.edits_applied, 100u);
  EXPECT_EQ(res.haptic.allocations_after_start, 0u);
  if (cpus.size() >= 2) {
    EXPECT_EQ(res.cpus.haptic_cpu, cpus.back());
    EXPECT_TRUE(res.haptic.realtime.pinned) << res.haptic.realtime.warning;
    EXPECT_EQ(allowedCpus(), cpus) << "the main thread's mask is put back";
  }
  // Tests run without mlockall (realtime off): under memory pressure (the ASan stage's
  // windowed tests beside this one) a code page may come back from disk once or twice.
  // A haptic thread that read the disk in its loop would show many.
  EXPECT_LE(res.haptic.usage.major_faults, 8) << "the haptic thread waited on the disk";
  EXPECT_EQ(res.proxies, "dense");  // the phantom fits the texture budget
  EXPECT_EQ(res.classification, "pre");
  // Every frame that applied cuts sent what they changed, in one update or more, and the
  // counts reach run --json (upload_calls_per_cut_frame, bytes_uploaded_per_cut_frame).
  EXPECT_GT(res.render.frames_with_cuts, 0u);
  EXPECT_GT(res.render.bytes_uploaded_for_cuts, 0u);
  EXPECT_GE(res.render.upload_calls_for_cuts, res.render.frames_with_cuts);
  test::glContext();  // the simulator's context is gone; ours again
  // Offline: the same spheres removed at once, as `microsim render --cut` does.
  Llo offline = encodeLlo(makeCraniotomyPhantom(64), {8, 0.0, 0}, nullptr, 8192, 4096);
  RemovalCounts removed;
  for (const glm::dvec3& c : g.cuts) {
    CutRecord r;
    for (int a = 0; a < 3; ++a) r.centre_mm[a] = float(c[a]);
    r.radius_mm = float(g.radius);
    r.dt_s = 0.0f;
    ASSERT_EQ(carveSphere(offline, TissueTable(), r, removed), EditStatus::kOk);
  }
  OctantRenderer renderer(offline);
  renderer.setTransferFunction(offline, TransferFunction::load(kConfig + "/tf/opaque.json"));
  renderer.setLighting(SimOptions().lighting);  // the simulator's: the coaxial light
  EXPECT_TRUE(renderer.lighting().on && renderer.lighting().coaxial);
  const Camera cam = cameraFor(res.scenario.supervisor, offline.meta());
  FrameTarget target(cam.width, cam.height);
  renderer.draw(offline, cam, {}, stepMm({}, offline.meta()), target);
  const Image offline_img = target.read();
  test::expectSimilar(res.supervisor, offline_img, 35.0, "sim_vs_offline_cuts");
  // Level of detail: the phantom's dense scan holds 4 levels and its detail is at its
  // own spacing; the microscope's close-up samples full detail, the supervisor's view
  // what its footprint allows (render/level_of_detail.h), as an offline draw of it.
  EXPECT_EQ(res.lod_levels, 4);
  EXPECT_EQ(res.detail_level, 0);
  EXPECT_EQ(res.eyes_max_level, 0);
  EXPECT_EQ(res.supervisor_max_level, renderer.maxLevelDrawn());
  // The loop's microscope frames were drawn incrementally (only what each frame's cuts
  // and tool moves damaged): the last one equals a fresh picture of the same state.
  // How many frames during the cuts could be partial depends on how much each frame's
  // damage covered, and so on the machine's load (under ASan every one may be whole);
  // in the rest at the end nothing changes, and those frames redraw nothing.
  EXPECT_GT(res.render.incremental_frames, 0u);
  EXPECT_LT(res.render.redrawn_pixel_fraction, 1.0);
  test::expectSimilar(res.microscope_live, res.microscope, 45.0, "sim_incremental_vs_fresh");
  int worst = 0;
  for (size_t i = 0; i < res.microscope.rgba.size(); ++i)
    worst = std::max(worst, std::abs(int(res.microscope.rgba[i]) - int(res.microscope_live.rgba[i])));
  EXPECT_LE(worst, 3);
  // And the cuts show: the uncut phantom looks different.
  const Llo uncut = encodeLlo(makeCraniotomyPhantom(64), {8, 0.0, 0});
  OctantRenderer r2(uncut);
  r2.setTransferFunction(uncut, TransferFunction::load(kConfig + "/tf/opaque.json"));
  r2.setLighting(SimOptions().lighting);
  r2.draw(uncut, cam, {}, stepMm({}, uncut.meta()), target);
  const Image uncut_img = target.read();
  size_t differ = 0;
  for (size_t i = 0; i < uncut_img.rgba.size(); i += 4) differ += uncut_img.rgba[i] != offline_img.rgba[i];
  EXPECT_GT(differ, 30u);
}

// Under a texture budget the phantom's bricks do not fit (issue 17): the render loop
// draws from a paged atlas, no cut is lost, and the loop's last (incremental) frame is
// the settled picture of the same state. (That a paged picture equals the whole
// atlas's, cuts into bricks not resident included, is tested in texture_budget_test.)
TEST(Simulator, APagedAtlasShowsTheScriptedCutsAndLosesNone) {
  test::glContext();
  GhostScenario g;
  SimOptions o = headless(g.path);
  // A third of the phantom's bricks.
  const Llo plain = encodeLlo(makeCraniotomyPhantom(64), {8, 0.0, 0});
  o.texture_budget_mb =
      double(OctantRenderer::atlasBudgetFor(plain, AtlasBorders::kCopied, plain.brickCount() / 3)) / 1048576.0;
  const SimResult res = runSimulation(o);
  ASSERT_EQ(res.edits_lost, 0u);
  ASSERT_GT(res.edits_applied, 100u);
  EXPECT_EQ(res.proxies, "regions");
  EXPECT_TRUE(res.paged);
  EXPECT_LE(res.texture_bytes, res.texture_budget);
  EXPECT_GT(res.bricks_paged_in, 0u);
  ASSERT_LT(res.texture_budget, OctantRenderer::atlasBudgetFor(plain, AtlasBorders::kCopied, plain.brickCount()));
  EXPECT_EQ(res.render_llo_checksum, res.llo_checksum);  // the render thread's copy has every edit
  // The cuts show: the uncut phantom drawn whole (every brick in its atlas) differs.
  test::glContext();
  OctantRenderer uncut(plain, Proxies::kRegions);
  ASSERT_FALSE(uncut.paged());
  uncut.setTransferFunction(plain, TransferFunction::load(kConfig + "/tf/opaque.json"));
  uncut.setLighting(SimOptions().lighting);
  FrameTarget target(res.microscope_camera.width, res.microscope_camera.height);
  uncut.draw(plain, res.microscope_camera, {}, stepMm({}, plain.meta()), target);
  EXPECT_LT(psnr(res.microscope, target.read()), 25.0);
  // The loop's own last frame (incremental, redrawn whole after frames that missed
  // bricks) is the same picture.
  test::expectSimilar(res.microscope_live, res.microscope, 45.0, "sim_paged_live_vs_fresh");
}

TEST(Simulator, NoEditIsLostAcrossATenSecondRenderStall) {
  test::glContext();
  // Cutting all the time, always into fresh tissue: passes across the head at
  // different heights (about 12 s of path).
  // It comes in from above: a tool that starts inside tissue touches nothing until out.
  std::string path = R"({"position_mm": [60, 80, 260]},{"position_mm": [60, 80, 120], "speed_mm_s": 400, "cut": true},)";
  for (int k = 0; k < 7; ++k) {
    const int z = 120 + 10 * k, y = 80 + 6 * k;
    path += std::string(k ? "," : "") + "{\"position_mm\": [60, " + std::to_string(y) + ", " + std::to_string(z) +
            "], \"speed_mm_s\": 40, \"cut\": true},{\"position_mm\": [140, " + std::to_string(y) + ", " +
            std::to_string(z) + "], \"speed_mm_s\": 40, \"cut\": true}";
  }
  GhostScenario g("", path);
  std::atomic<int64_t> stall{0};
  SimOptions o = headless(g.path);
  o.seconds = 12.0;
  o.loop_script = true;
  o.test.render_stall_until_ns = &stall;
  bool armed = false;
  o.on_progress = [&](const LiveFigures& f) {
    if (!armed && f.seconds >= 0.9) {  // from about 1 s: the render thread sleeps for 10 s
      stall = monotonicNs() + 10'000'000'000LL;
      armed = true;
    }
  };
  const SimResult res = runSimulation(o);
  ASSERT_TRUE(armed);
  EXPECT_EQ(res.edits_lost, 0u);
  EXPECT_EQ(res.edits_sent, res.edits_applied);
  EXPECT_EQ(res.haptic.cuts_paused_ring_full, 0u);
  EXPECT_GT(res.edits_sent, 5000u);  // it kept cutting through the stall
  // The haptic thread kept its period: ticks plus skipped deadlines cover the run.
  EXPECT_GT(res.haptic.ticks + res.haptic.overruns, uint64_t(11.0 * 1000));
  EXPECT_GT(res.haptic.ticks, uint64_t(6.0 * 1000));  // generous for a noisy VM
  EXPECT_EQ(res.haptic.allocations_after_start, 0u);
  // The operating field stepped every 20 ticks through the stall: the frames do not pace it.
  ASSERT_TRUE(res.field);
  EXPECT_EQ(res.field_metrics.steps, (res.haptic.ticks + 19) / 20);
  EXPECT_EQ(res.field_lost, 0u);
}

// The scenario's "classification" reaches the renderer that draws the views.
TEST(Simulator, TheScenarioChoosesHowTheViewsClassify) {
  test::glContext();
  GhostScenario g;
  std::string text;
  {
    std::ifstream in(g.path);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(g.path) << "{\"classification\": \"post\", " << text.substr(1);
  SimOptions o = headless(g.path);
  o.seconds = 1.0;
  const SimResult res = runSimulation(o);
  EXPECT_EQ(res.scenario.classification, Classification::kPost);
  EXPECT_EQ(res.proxies, "dense");
  EXPECT_EQ(res.classification, "post");
}

TEST(Simulator, DeviceFaultsAreSurvivedAndReported) {
  test::glContext();
  GhostScenario g(R"("faults": {"disconnects": [[0.3, 0.2]], "drop_probability": 0.05}, )");
  SimOptions o = headless(g.path);
  o.output_dir = g.dir.file("out");
  std::vector<std::string> notes;
  o.on_note = [&](const std::string& n) { notes.push_back(n); };
  const SimResult res = runSimulation(o);
  EXPECT_EQ(res.haptic.fault_episodes[size_t(IoStatus::kDisconnected)], 1u);
  // 200 ticks on a quiet machine; a loaded one skips ticks (overruns), so only "many".
  EXPECT_GE(res.haptic.fault_ticks[size_t(IoStatus::kDisconnected)], 20u);
  EXPECT_GT(res.render.frames, 5u);  // kept running
  EXPECT_EQ(res.edits_lost, 0u);
  // The disconnect's start wrote the black box out, once, and said where.
  ASSERT_EQ(res.blackbox_files.size(), 1u);
  EXPECT_EQ(res.blackbox_files[0], g.dir.file("out") + "/blackbox-001-device-fault.csv");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("written to " + res.blackbox_files[0] + " (device fault)"), std::string::npos) << notes[0];
  std::ifstream csv(res.blackbox_files[0]);
  std::string header, line, last;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("tick,time_ns,period_error_us,", 0), 0u) << header;
  size_t rows = 0;
  while (std::getline(csv, line)) {
    last = line;
    ++rows;
  }
  EXPECT_GT(rows, 50u);  // the ticks of the 0.3 s before it: 300 on a quiet machine, fewer on a loaded one
  // The last row is the fault's first tick: io_status disconnected, safe.
  EXPECT_NE(last.find("," + std::to_string(int(IoStatus::kDisconnected)) + ",1,"), std::string::npos) << last;
}

// The scenario's GPIO panel, wired by runSimulation as on the operating table, with
// fake lines (no gpiolib here): the footswitch gates the cuts, the tick line toggles
// every tick, the fault line goes high in the safe state.
TEST(Simulator, TheScenariosGpioPanelGatesCutsTicksAndSignalsFaults) {
  test::glContext();
  GhostScenario g(R"("faults": {"disconnects": [[0.3, 0.1]]}, )");
  {
    std::ifstream in(g.path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("{"), 1, R"({"gpio": {"footswitch": {"chip": "gpiochip0", "name": "FOOT"}, "tick": {"chip": "gpiochip0", "offset": 4},
      "fault": {"chip": "gpiochip0", "name": "FAULT"}, "debounce_ticks": 3}, )");
    std::ofstream(g.path) << text;
  }
  for (const bool pressed : {false, true}) {
    std::map<std::string, std::shared_ptr<FakeGpioLine>> lines;
    SimOptions o = headless(g.path);
    o.test.open_gpio_line = [&](const GpioLineSpec& l, bool output) -> std::unique_ptr<GpioLine> {
      auto f = std::make_shared<FakeGpioLine>();
      if (l.name == "FOOT") f->value = pressed ? 1 : 0;
      EXPECT_EQ(output, l.name != "FOOT") << l.describe();
      lines[l.describe()] = f;
      return std::make_unique<Handle>(f);
    };
    const SimResult res = runSimulation(o);
    ASSERT_EQ(lines.size(), 3u);
    if (pressed) {
      EXPECT_GT(res.edits_sent, 100u);
    } else {
      EXPECT_EQ(res.edits_sent, 0u) << "the script cuts, but the footswitch is up";
    }
    EXPECT_GE(lines["gpiochip0:4"]->writes, res.haptic.ticks);  // once per read: every tick
    EXPECT_GE(lines["gpiochip0:FAULT"]->rises, 1u);              // the disconnect
    EXPECT_EQ(res.haptic.fault_episodes[size_t(IoStatus::kDisconnected)], 1u);
  }
}

TEST(Simulator, SigusrOneWritesTheBlackBoxAndRearmsIt) {
  test::glContext();
  GhostScenario g;
  SimOptions o = headless(g.path);
  o.output_dir = g.dir.file("out");
  int raised = 0;
  o.on_progress = [&](const LiveFigures& f) {
    // Twice, a while apart: the first dump must have re-armed the box for the second.
    if ((raised == 0 && f.seconds > 0.5) || (raised == 1 && f.seconds > 1.0)) {
      std::raise(SIGUSR1);
      ++raised;
    }
  };
  const SimResult res = runSimulation(o);
  ASSERT_EQ(raised, 2);
  ASSERT_EQ(res.blackbox_files.size(), 2u);
  EXPECT_EQ(res.blackbox_files[1], g.dir.file("out") + "/blackbox-002-request.csv");
  for (const std::string& f : res.blackbox_files) EXPECT_TRUE(test::haveFile(f)) << f;
  EXPECT_EQ(res.haptic.allocations_after_start, 0u);
  // The handler is gone with the run: SIGUSR1 is back to what it was.
  struct sigaction now {};
  sigaction(SIGUSR1, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

// The scenario text is refused, and the error names `field`.
void expectRefusedNaming(const std::string& json, const std::string& field) {
  try {
    (void)parseScenario(json, "s.json", ".");
    ADD_FAILURE() << "accepted: " << json;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Scenario, TheDefaultScenarioLoadsAndBadOnesNameTheField) {
  const Scenario s = loadScenario(kConfig + "/scenarios/craniotomy.json");
  EXPECT_FALSE(s.volume.empty());
  EXPECT_TRUE(test::haveFile(s.probe_script));
  test::TempDir dir;
  std::ofstream(dir.file("bad.json")) << R"({"variants": [{"volume": "phantom:64", "probe_script": "x.json",
      "microscope": {"fov_deg": 500}}]})";
  try {
    loadScenario(dir.file("bad.json"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("microscope.fov_deg"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ProbeScript::parse(R"({"waypoints": [{"position_mm": [1, 2]}]})", "p.json"), InputError);
  // The atlas layout is named, and an unknown one is refused by field.
  EXPECT_EQ(s.atlas_borders, AtlasBorders::kCopied);
  const std::string variants = R"("variants": [{"volume": "phantom:64", "probe_script": "x.json"}])";
  EXPECT_EQ(parseScenario(R"({"atlas_borders": "none", )" + variants + "}", "s.json", ".").atlas_borders,
            AtlasBorders::kNone);
  expectRefusedNaming(R"({"atlas_borders": "thin", )" + variants + "}", "atlas_borders");
  // The texture budget: the renderer's default unless the scenario names one; none
  // under a megabyte.
  EXPECT_EQ(s.texture_budget_mb, 0.0);
  EXPECT_EQ(parseScenario(R"({"texture_budget_mb": 64, )" + variants + "}", "s.json", ".").texture_budget_mb, 64.0);
  expectRefusedNaming(R"({"texture_budget_mb": 0.5, )" + variants + "}", "texture_budget_mb");
  // So is the dense renderer's classification: pre-integrated unless the scenario says.
  EXPECT_EQ(s.classification, Classification::kPre);
  EXPECT_EQ(parseScenario(R"({"classification": "post", )" + variants + "}", "s.json", ".").classification,
            Classification::kPost);
  expectRefusedNaming(R"({"classification": "preintegrated", )" + variants + "}", "classification");
}

// The shipped craniotomy on ch2: the vessel runs through the brain past the tumour,
// close enough to be at risk and apart from it.
TEST(Scenario, TheCraniotomyVesselLiesInBrainBesideTheTumour) {
  MICROSIM_REQUIRE_FILE(MICROSIM_CH2);
  const Scenario s = loadScenario(kConfig + "/scenarios/craniotomy.json");
  ASSERT_EQ(s.volume, MICROSIM_CH2);
  ASSERT_TRUE(s.source.vessel && s.source.tumour);
  const Volume v = loadVolume(s.volume, s.source);
  const glm::dvec3 sp = v.spacing_mm;
  std::vector<glm::dvec3> vessel, tumour;
  for (int z = 0; z < v.dims.z; ++z)
    for (int y = 0; y < v.dims.y; ++y)
      for (int x = 0; x < v.dims.x; ++x) {
        const uint8_t l = v.labels[v.index(x, y, z)];
        const glm::dvec3 p = (glm::dvec3(x, y, z) + 0.5) * sp;
        if (l == kLabelVessel) vessel.push_back(p);
        if (l == kLabelTumour) tumour.push_back(p);
      }
  // Its volume: the tube along the curve, less what falls outside the brain mask.
  const std::vector<glm::dvec3> line = vesselCentreline(*s.source.vessel, 0.25);
  double length = 0;
  for (size_t i = 1; i < line.size(); ++i) length += glm::length(line[i] - line[i - 1]);
  const double r = s.source.vessel->radius_mm;
  const double tube = 3.14159265 * r * r * length, mm3 = double(vessel.size()) * sp.x * sp.y * sp.z;
  EXPECT_GT(length, 50.0);
  EXPECT_GT(mm3, 0.7 * tube) << "most of the vessel lies in brain";
  EXPECT_LT(mm3, 1.15 * tube);
  // Its distance from the tumour: at risk (a few mm), never touching.
  double closest = 1e9;
  for (const glm::dvec3& a : vessel)
    for (const glm::dvec3& b : tumour) closest = std::min(closest, glm::length(a - b));
  EXPECT_GE(closest, 2.0);
  EXPECT_LE(closest, 5.0);
}

}  // namespace
}  // namespace microsim

namespace microsim {
namespace {

// The console's controls go through the same ControlQueue as the keys; here a test
// pushes them, headless, from the per-frame hook.
struct Pushed {
  bool done = false;
};

TEST(Controls, PauseHoldsTheProbeSafeWithNoForceAndNoCut) {
  GhostScenario g;
  test::TempDir dir;
  SimOptions o = headless(g.path);
  o.seconds = 2.0;
  o.record_path = dir.file("paused.h5");
  Pushed p;
  o.on_frame = [&p](const FrameView& f, ControlQueue& q) {
    if (!p.done && f.edits_sent > 0) {  // in the middle of the first cut
      q.push({Command::kTogglePause});
      p.done = true;
    }
  };
  const SimResult res = runSimulation(o);
  ASSERT_TRUE(p.done);
  EXPECT_TRUE(res.render.last_tool.safe);
  const SessionRecording rec = readSession(o.record_path);
  size_t paused_ticks = 0;
  bool seen = false;
  for (const SessionTick& t : rec.ticks) {
    seen = seen || (t.flags & kTickPaused);
    if (!seen) continue;
    ++paused_ticks;
    EXPECT_TRUE(t.flags & kTickSafe) << "tick " << t.tick;
    EXPECT_FALSE(t.flags & kTickCutSent) << "tick " << t.tick;
    EXPECT_EQ(t.force_scene_n[0] * t.force_scene_n[0] + t.force_scene_n[1] * t.force_scene_n[1] + t.force_scene_n[2] * t.force_scene_n[2], 0.0);
  }
  EXPECT_GT(paused_ticks, 500u);
  EXPECT_TRUE(hasEvent(rec.events, "pause"));
}

TEST(Controls, ResetRestoresTheScenesLloExactlyOnBothCopiesAndReplaysBitForBit) {
  GhostScenario g;
  SimOptions o = headless(g.path);
  o.seconds = 3.0;  // the script's cuts are over by 2 s; the tool then waits out of the head
  o.record_path = g.dir.file("reset.h5");  // beside the files its scenario names, as replay requires
  Pushed p;
  uint64_t edits_before = 0;
  o.on_frame = [&](const FrameView& f, ControlQueue& q) {
    if (!p.done && f.seconds >= 2.0) {
      edits_before = f.edits_sent;
      q.push({Command::kReset});
      p.done = true;
    }
  };
  const SimResult res = runSimulation(o);
  ASSERT_TRUE(p.done);
  EXPECT_GT(edits_before, 10u);
  EXPECT_EQ(res.resets, 1u);
  EXPECT_EQ(res.render.resets, 1u);
  EXPECT_EQ(res.edits_lost, 0u);
  EXPECT_EQ(res.llo_checksum, res.initial_llo_checksum);
  EXPECT_EQ(res.render_llo_checksum, res.initial_llo_checksum);
  // The scene is back to the scan, but what was removed before the reset (skin and skull
  // here) stays counted, in the metrics and the score alike: a reset does not undo harm.
  EXPECT_GT(res.score.healthy_removed_mm3 + res.score.approach_removed_mm3, 0.0);
  EXPECT_EQ(res.metrics.approach_removed_mm3 + res.metrics.healthy_removed_mm3,
            res.score.healthy_removed_mm3 + res.score.approach_removed_mm3);
  EXPECT_GT(res.metrics.path_length_mm, 0.0);  // what the trainee did still counts
  const ReplayResult r = replaySession(o.record_path);
  EXPECT_TRUE(r.matches()) << r.ticks_differing << " ticks differ from " << r.first_difference_tick;
  EXPECT_EQ(r.llo_checksum, res.initial_llo_checksum);
  EXPECT_TRUE(hasEvent(r.events, "reset"));
}

TEST(Controls, AHiddenLabelLeavesNoTraceInTheNextFrame) {
  GhostScenario g;
  test::TempDir dir;
  auto run = [&](bool hide) {
    SimOptions o = headless(g.path);
    o.seconds = 2.5;  // frames 2 and 4 and some after them, on a loaded machine too
    o.record_path = hide ? dir.file("hide.h5") : "";
    o.on_frame = [hide](const FrameView& f, ControlQueue& q) {
      if (f.frame == 2) q.push({Command::kTogglePause});  // nothing moves from here
      if (hide && f.frame == 4) q.push({Command::kToggleLabel, 1});  // the skin
    };
    return runSimulation(o);
  };
  const SimResult shown = run(false), hidden = run(true);
  // The frame after the hide, drawn incrementally as the loop draws, is the picture a
  // full redraw with the skin hidden gives; and not the one with the skin.
  EXPECT_EQ(hidden.microscope_live.rgba, hidden.microscope.rgba);
  EXPECT_NE(hidden.microscope.rgba, shown.microscope.rgba);
  EXPECT_EQ(shown.microscope_live.rgba, shown.microscope.rgba);
  const SessionRecording rec = readSession(dir.file("hide.h5"));
  EXPECT_TRUE(hasEvent(rec.events, "hide", "1 skin"));
}

TEST(Controls, ZoomFocusMoveAndProjectionChangeTheTraineesView) {
  // The tool stays far out of the head: every run draws the same scene, only the view moves.
  GhostScenario g("", R"({"position_mm": [100, 100, 3000]}, {"position_mm": [100, 100, 3001], "speed_mm_s": 1})");
  auto run = [&](std::vector<ControlCommand> cmds) {
    SimOptions o = headless(g.path);
    // The commands go in at frame 2, and frames follow them whatever the machine's pace
    // (the fresh-clone CI's ASan stage once reached frame 4 only at the end of 1 s).
    o.seconds = 2.0;
    auto pushed = std::make_shared<bool>(false);
    o.on_frame = [cmds, pushed](const FrameView& f, ControlQueue& q) {
      if (f.frame == 2) {
        for (const ControlCommand& c : cmds) q.push(c);
        *pushed = true;
      }
    };
    SimResult r = runSimulation(o);
    EXPECT_TRUE(*pushed) << "the run ended before its second frame";
    return r;
  };
  const SimResult plain = run({});
  for (const ControlCommand& c : std::vector<ControlCommand>{{Command::kZoom, 0, 0.5},
                                                             {Command::kFocus, 0, 10.0},
                                                             {Command::kMove, 0, 8.0, -4.0},
                                                             {Command::kToggleProjection}}) {
    const SimResult moved = run({c});
    // The next frames show the new view whole (no trace of the old one), and it differs.
    EXPECT_EQ(moved.microscope_live.rgba, moved.microscope.rgba) << int(c.what);
    EXPECT_NE(moved.microscope.rgba, plain.microscope.rgba) << int(c.what);
  }
  // Home puts the scenario's view back.
  const SimResult home = run({{Command::kZoom, 0, 0.5}, {Command::kMove, 0, 8.0, 0.0}, {Command::kViewHome}});
  EXPECT_EQ(home.microscope.rgba, plain.microscope.rgba);
}

// The microscope's pedals on GPIO: each press one zoom or focus step, through the same
// queue as the keys.
TEST(Controls, TheMicroscopesGpioPedalsZoomAndFocus) {
  GhostScenario g("", R"({"position_mm": [100, 100, 3000]}, {"position_mm": [100, 100, 3001], "speed_mm_s": 1})");
  {
    std::ifstream in(g.path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("{"), 1, R"({"gpio": {"zoom_in": {"chip": "gpiochip0", "name": "ZOOM+"},
      "focus_in": {"chip": "gpiochip0", "name": "FOCUS+"}}, )");
    std::ofstream(g.path) << text;
  }
  std::map<std::string, std::shared_ptr<FakeGpioLine>> lines;
  SimOptions o = headless(g.path);
  o.seconds = 4.0;  // frame 14 and after, on a loaded machine too
  o.test.open_gpio_line = [&](const GpioLineSpec& l, bool output) -> std::unique_ptr<GpioLine> {
    EXPECT_FALSE(output);
    auto f = std::make_shared<FakeGpioLine>();
    lines[l.name] = f;
    return std::make_unique<Handle>(f);
  };
  // Two presses of zoom-in, one of focus-in, each held a few frames.
  o.on_frame = [&](const FrameView& f, ControlQueue&) {
    lines["ZOOM+"]->value = (f.frame >= 3 && f.frame < 7) || (f.frame >= 10 && f.frame < 14);
    lines["FOCUS+"]->value = f.frame >= 3 && f.frame < 7;
  };
  const SimResult res = runSimulation(o);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR(res.microscope_camera.fov_deg, res.scenario.microscope.fov_deg / (kZoomStep * kZoomStep), 1e-9);
  const glm::dvec3 moved = res.microscope_camera.target;
  EXPECT_GT(glm::length(moved - cameraFor(res.scenario.microscope, loadScenarioLlo(res.scenario).meta()).target), 1.9);
}

// T takes up the scenario's next instrument: it cuts with its own radius from the next
// tick, the recording has the change as an input and a "tool" event, and replays.
TEST(Controls, ATakenUpToolCutsWithItsRadiusAndTheRecordingReplaysIt) {
  GhostScenario g;
  {
    std::ifstream in(g.path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("{"), 1, R"({"tools": [{"kind": "small_ablator", "radius_mm": 3}], )");
    std::ofstream(g.path) << text;
  }
  SimOptions o = headless(g.path);
  o.record_path = g.dir.file("tools.h5");
  bool switched = false;
  o.on_frame = [&](const FrameView& f, ControlQueue& q) {
    if (!switched && f.edits_sent > 20) {
      q.push({Command::kNextTool});
      switched = true;
    }
  };
  const SimResult res = runSimulation(o);
  ASSERT_TRUE(switched);
  ASSERT_EQ(res.scenario.tools.size(), 2u);
  const SessionRecording rec = readSession(o.record_path);
  size_t probe_cuts = 0, sucker_cuts = 0;
  for (const SessionTick& t : rec.ticks) {
    if (!(t.flags & kTickCutSent)) continue;
    if (t.tool == 0) {
      EXPECT_EQ(t.cut_radius_mm, 6.0f);
      ++probe_cuts;
    } else {
      EXPECT_EQ(t.cut_radius_mm, 3.0f);
      ++sucker_cuts;
    }
  }
  EXPECT_GT(probe_cuts, 0u);
  EXPECT_GT(sucker_cuts, 0u);
  EXPECT_TRUE(hasEvent(rec.events, "tool", "1 small_ablator"));
  const ReplayResult r = replaySession(o.record_path);
  EXPECT_TRUE(r.matches()) << r.ticks_differing << " ticks differ from " << r.first_difference_tick;
}

TEST(Controls, KeysMapToTheCommandsTheHelpLists) {
  using K = GlContext::Key;
  EXPECT_EQ(commandForKey({K::kP})->what, Command::kTogglePause);
  EXPECT_FALSE(commandForKey({K::kR, false}).has_value());  // a stray R never resets
  EXPECT_EQ(commandForKey({K::kR, true})->what, Command::kReset);
  EXPECT_EQ(commandForKey({K::k5})->label, 5);
  EXPECT_LT(commandForKey({K::kPlus})->amount, 1.0);  // + magnifies
  EXPECT_EQ(commandForKey({K::kF12})->what, Command::kScreenshot);
  EXPECT_FALSE(commandForKey({K::kA}).has_value());
  EXPECT_GE(keyHelp().size(), 10u);
}

}  // namespace
}  // namespace microsim

namespace microsim {
namespace {

// The pixels the colour of blood: red well above green and blue, as no tissue of the
// surgical transfer function is (skin and bone are tan and white, brain pink-grey).
std::vector<glm::dvec2> bloodPixels(const Image& im) {
  std::vector<glm::dvec2> out;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const uint8_t* p = im.pixel(x, y);
      if (p[0] > 60 && p[0] > 2.5 * p[1] && p[0] > 2.5 * p[2]) out.push_back({x, y});
    }
  return out;
}

// The craniotomy scenario with its bleeding switched off: beside config/'s files.
std::string withoutBleeding(test::TempDir& dir) {
  namespace fs = std::filesystem;
  for (const char* f : {"tissues.json", "instruments.json", "tf", "probe"}) fs::create_symlink(kConfig + "/" + f, dir.file(f));
  fs::create_directories(dir.file("scenarios"));
  std::ifstream in(kConfig + "/scenarios/craniotomy.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("\"bleeding\": {");
  text.insert(at + std::strlen("\"bleeding\": {"), "\"enabled\": false, ");
  std::ofstream(dir.file("scenarios/craniotomy.json")) << text;
  return dir.file("scenarios/craniotomy.json");
}

// The microscope as the hole has bled for a second and more, the drill lifted out of its
// floor: blood where the hole is, and none at the same moment of the same session with
// the scenario's bleeding off.
constexpr double kPictureAtS = 25.5;
void expectBloodInTheHole(const Image& wet_picture, const Camera& cam, test::TempDir& dir) {
  ASSERT_GT(wet_picture.width, 0) << "no picture at " << kPictureAtS << " s";
  SimOptions o = headless(withoutBleeding(dir));
  o.probe_script = kConfig + "/probe/bleeding_ch2.json";
  o.seconds = kPictureAtS;
  const SimResult without = runSimulation(o);
  ASSERT_FALSE(without.field);
  const std::vector<glm::dvec2> blood = bloodPixels(wet_picture);
  const size_t wet = blood.size(), dry = bloodPixels(without.microscope).size();
  // The hole is 6 mm across: about 40 pixels wide in the 320-pixel view of a 48 mm field.
  EXPECT_GT(wet, 400u) << "blood in the hole";
  EXPECT_LT(dry, 20u) << "nothing the colour of blood without it";
  // Where: about the hole's axis as the microscope sees it.
  const glm::dvec4 clip = cam.proj() * cam.view() * glm::dvec4(137.4, 135.7, 132.9, 1.0);
  const glm::dvec2 hole((clip.x / clip.w + 1.0) * 0.5 * cam.width, (1.0 - clip.y / clip.w) * 0.5 * cam.height);
  glm::dvec2 centre(0.0);
  for (const glm::dvec2& p : blood) centre += p / double(std::max<size_t>(1, wet));
  EXPECT_NEAR(centre.x, hole.x, 25.0);
  EXPECT_NEAR(centre.y, hole.y, 25.0);
  std::printf("blood pixels %zu (dry %zu), centred at (%.0f, %.0f), the hole's axis at (%.0f, %.0f)\n", wet, dry, centre.x,
              centre.y, hole.x, hole.y);
}

// The issue's scripted session on ch2 (config/probe/bleeding_ch2.json): a burr hole
// through the vessel, the bleeding, the aspirator, the bipolar.
TEST(Bleeding, ACutVesselBleedsUntilCoagulatedShowsInTheMicroscopeIsSuctionedAndReplaysExactly) {
  MICROSIM_REQUIRE_FILE(MICROSIM_CH2);
  test::glContext();
  test::TempDir dir;
  SimOptions o = headless(kConfig + "/scenarios/craniotomy.json");
  o.probe_script = kConfig + "/probe/bleeding_ch2.json";
  o.record_path = dir.file("bleeding.h5");
  o.picture_at_s = kPictureAtS;
  const SimResult r = runSimulation(o);
  ASSERT_TRUE(r.field);
  expectBloodInTheHole(r.picture_at, r.microscope_camera, dir);
  EXPECT_EQ(r.field_lost, 0u);
  const BleedingSource* vessel = nullptr;
  for (const BleedingSource& s : r.field_sources)
    if (s.vessel) {
      EXPECT_EQ(vessel, nullptr) << "one cut, one vessel source";
      vessel = &s;
    }
  ASSERT_NE(vessel, nullptr) << "the burr went through the vessel";
  EXPECT_EQ(vessel->state, BleedingSource::kCoagulated) << "the bipolar sealed it";
  // Its flow: the tissue table's 150 mm/s through the scenario's 1.5 mm lumen.
  const double q = 150.0 * 3.14159265358979323846 * 1.5 * 1.5 * 1e-3;
  const double open_s = vessel->controlled_s - vessel->opened_s;
  EXPECT_NEAR(vessel->lost_ml, q * open_s, q * 0.021) << "the flow times the time it was open, to a step";
  EXPECT_GT(open_s, 8.0);
  EXPECT_LT(open_s, 20.0);
  // The loss grows at the vessel's flow while it is open and (oozes aside: bone and brain,
  // a few hundredths of a mL a second at most) stops once it is sealed.
  const std::vector<FieldSample>& h = r.field_history;
  ASSERT_GT(h.size(), 100u);
  const auto lossAt = [&](double t) {
    for (const FieldSample& s : h)
      if (s.t_s >= t) return s.blood_loss_ml;
    return h.back().blood_loss_ml;
  };
  const double t0 = vessel->opened_s + 1.0, t1 = vessel->controlled_s - 0.2;
  EXPECT_GE((lossAt(t1) - lossAt(t0)) / (t1 - t0), q * 0.99);
  const double after = vessel->controlled_s + 0.2, end = h.back().t_s;
  EXPECT_LT((lossAt(end) - lossAt(after)) / (end - after), 0.1 * q);
  // The aspirator at the hole's floor: the standing blood falls while it sucks, though the
  // vessel still bleeds (3 mL/s against 1.06).
  // (From when it first takes blood up: how fast the burr goes through the bone, and so
  // the times, depends on the ticks' timing.)
  size_t first_suction = 0;
  while (first_suction < h.size() && h[first_suction].suctioned_ml <= 0.0) ++first_suction;
  ASSERT_LT(first_suction, h.size()) << "the aspirator took no blood up";
  double peak = 0.0, low_after_peak = 1e9;
  for (size_t k = 0; k < h.size(); ++k) {
    if (k <= first_suction) peak = std::max(peak, h[k].in_field_ml);
    if (h[k].t_s > h[first_suction].t_s && h[k].t_s <= h[first_suction].t_s + 2.5)
      low_after_peak = std::min(low_after_peak, h[k].in_field_ml);
  }
  EXPECT_GT(peak, 0.3) << "the hole filled";
  EXPECT_LT(low_after_peak, 0.5 * peak) << "the aspirator lowered the pool";
  EXPECT_GT(r.field_metrics.suctioned_ml, 1.0);
  for (const BleedingSource& s : r.field_sources) {
    if (s.state == BleedingSource::kOpen) {
      EXPECT_FALSE(s.vessel) << "only oozes (brain's die away over a minute) still open";
    }
  }
  EXPECT_GT(r.metrics.blood_loss_ml, 0.0);
  // The rinse: the scenario's 1 mL/s for the script's second with the irrigation pedal,
  // poured into the hole and taken up with what blood was left.
  EXPECT_NEAR(r.field_metrics.rinse_ml, 1.0, 0.021);
  EXPECT_LT(r.field_metrics.in_field_ml, 0.1);
  std::printf("vessel open %.2f s, lost %.2f mL (flow %.3f mL/s); peak standing %.2f mL, %.2f mL under suction; %s\n",
              open_s, vessel->lost_ml, q, peak, low_after_peak, r.field_checksum.c_str());
  // The replay: the same field, bit for bit.
  const ReplayResult rr = replaySession(o.record_path);
  EXPECT_EQ(rr.field_checksum, r.field_checksum);
  EXPECT_TRUE(rr.fieldMatches());
  EXPECT_TRUE(rr.matches());
  EXPECT_EQ(rr.field_metrics.blood_loss_ml, r.field_metrics.blood_loss_ml);
}

}  // namespace
}  // namespace microsim
