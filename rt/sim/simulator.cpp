#include "rt/sim/simulator.h"

#include "rt/sim/session_ui.h"
#include "scene/proximity.h"

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "devices/gpio.h"
#include "devices/probe_factory.h"
#include "devices/mouse_probe.h"
#include "devices/sim_probe.h"
#include "rt/field_loop.h"
#include "rt/record/recorder.h"
#include "rt/record/replay_probe.h"
#include "rt/sim/blackbox_dump.h"
#include "rt/sim/replay.h"
#include "rt/sim/view_setup.h"
#include "scene/error.h"
#include "scene/llo_encode.h"
#include "scene/llo_checksum.h"
#include "scene/llo_file.h"

namespace microsim {

namespace {

// The probe the options ask for (not yet opened). Setup time; throws InputError for a
// bad choice or config.
std::unique_ptr<Probe> makeProbe(const SimOptions& o, const Scenario& sc, const glm::dvec3& extent_mm, MouseInput& mouse) {
  if (o.device == "sim") {
    ProbeScript script = ProbeScript::load(o.probe_script.empty() ? sc.probe_script : o.probe_script);
    if (o.loop_script) script.loop = true;
    return std::make_unique<SimProbe>(std::move(script));
  }
  if (o.device.rfind("replay:", 0) == 0) {
    const std::string file = o.device.substr(7);
    if (file.empty()) throw InputError("--device", "replay:FILE needs a recording (microsim run --record FILE)");
    return std::make_unique<ReplayProbe>(file, o.loop_script);
  }
  if (o.device == "mouse") {
    if (o.headless) throw InputError("--device mouse", "the mouse needs a window (drop --headless)");
    return std::make_unique<MouseProbe>(mouse, glm::dvec3(0.0), extent_mm);
  }
  if (isDeviceKind(o.device)) {
    const std::string file = !o.device_config.empty() || o.device == "hid"
                                 ? o.device_config
                                 : shippedConfig(o.device == "usb" ? "devices/microsim_usb_probe.json" : "devices/novint_falcon.json");
    return makeDeviceProbe(o.device, file, o.device_path, o.firmware).probe;
  }
  throw InputError("--device", "'" + o.device +
                                   "' is not a probe this build knows (sim, mouse, hid, usb, falcon, falcon-emulator, replay:FILE)");
}

// The probe behind the scenario's GPIO panel: footswitch, clutch, tick and fault lines.
std::unique_ptr<Probe> withGpioPanel(std::unique_ptr<Probe> probe, const GpioPanelSpec& spec, const GpioLineOpener& open_line) {
  const GpioLineOpener open = open_line ? open_line : [](const GpioLineSpec& l, bool output) {
    return openGpioLine(l, output, "microsim");
  };
  auto line = [&](const std::optional<GpioLineSpec>& l, bool output, const char* role) -> std::unique_ptr<GpioLine> {
    if (!l) return nullptr;
    try {
      return open(*l, output);
    } catch (const DeviceError& e) {
      throw DeviceError(std::string("the scenario's GPIO ") + role + " line (" + l->describe() + "): " + e.what());
    }
  };
  // In this order, so that the first bad line is the one reported.
  auto foot = line(spec.footswitch, false, "footswitch");
  auto clutch = line(spec.clutch, false, "clutch");
  auto tick = line(spec.tick, true, "tick");
  auto fault = line(spec.fault, true, "fault");
  auto irrigate = line(spec.irrigate, false, "irrigate");
  return std::make_unique<GpioPanel>(std::move(probe), std::move(foot), std::move(clutch), std::move(tick), std::move(fault),
                                     spec.debounce_ticks, std::move(irrigate));
}

std::vector<std::string> toolNames(const Scenario& sc) {
  std::vector<std::string> n;
  for (const ToolSpec& t : sc.tools) n.push_back(t.name);
  return n;
}

// The microscope's pedals, opened as the panel's lines are (setup; DeviceError naming the line).
std::unique_ptr<MicroscopePedals> microscopePedals(const GpioPanelSpec& spec, const GpioLineOpener& open_line) {
  const GpioLineOpener open = open_line ? open_line : [](const GpioLineSpec& l, bool output) {
    return openGpioLine(l, output, "microsim");
  };
  auto line = [&](const std::optional<GpioLineSpec>& l, const char* role) -> std::unique_ptr<GpioLine> {
    if (!l) return nullptr;
    try {
      return open(*l, false);
    } catch (const DeviceError& e) {
      throw DeviceError(std::string("the scenario's GPIO ") + role + " pedal (" + l->describe() + "): " + e.what());
    }
  };
  auto zi = line(spec.zoom_in, "zoom_in");
  auto zo = line(spec.zoom_out, "zoom_out");
  auto fi = line(spec.focus_in, "focus_in");
  auto fo = line(spec.focus_out, "focus_out");
  return std::make_unique<MicroscopePedals>(std::move(zi), std::move(zo), std::move(fi), std::move(fo));
}

// llvmpipe sizes its rasteriser pool from the machine's CPU count; with the haptic
// CPU taken, ask for as many as are left (unless the user chose a number).
void useRenderCpus(const CpuPlan& cpus) {
  if (cpus.others.empty()) return;
  setenv("LP_NUM_THREADS", std::to_string(cpus.others.size()).c_str(), /*overwrite=*/0);
}

// A file's text for the recording's metadata; "" when it is not a readable file.
std::string textOf(const std::string& path) {
  std::error_code ec;
  if (path.empty() || !std::filesystem::is_regular_file(path, ec)) return "";
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The recording's metadata: what the session ran on.
SessionMeta sessionMeta(const SimOptions& o, const Scenario& sc, const std::string& tf, const Probe& probe, const Llo& llo,
                        const std::string& initial_checksum) {
  SessionMeta m;
  m.software_version = MICROSIM_VERSION;
  m.trainee = o.trainee;
  m.started_utc = utcNowIso();
  m.scenario_path = std::filesystem::absolute(sc.file).string();
  m.scenario_json = textOf(sc.file);
  const std::string base = std::filesystem::path(sc.file).parent_path().string();  // where its paths resolve
  m.config_dir = std::filesystem::absolute(base.empty() ? "." : base).string();
  m.tissues_path = sc.tissues;
  m.tissues_json = textOf(sc.tissues);
  m.instruments_path = sc.instruments;
  m.instruments_json = sc.instruments_json;
  m.tf_path = tf;
  m.tf_json = textOf(tf);
  m.device = o.device;
  m.device_name = probe.capabilities().name;
  m.device_config_path = !o.device_config.empty() ? o.device_config
                         : o.device == "sim"      ? (o.probe_script.empty() ? sc.probe_script : o.probe_script)
                                                  : "";
  m.device_config_json = textOf(m.device_config_path);
  m.max_force_n = probe.capabilities().max_force_n;
  m.max_stiffness_n_per_mm = probe.capabilities().max_stiffness_n_per_mm;
  m.volume = sc.volume;
  for (int a = 0; a < 3; ++a) {
    m.dims[a] = llo.meta().dims[a];
    m.spacing_mm[a] = llo.meta().spacing_mm[a];
  }
  m.initial_llo_checksum = initial_checksum;
  return m;
}

// The tick ring between the haptic thread and the recorder: 5 s of ticks (~1 MiB).
// A longer disk stall drops ticks from the recording (counted), never a cut.
constexpr size_t kRecordRingTicks = 5000;

}  // namespace

Llo loadScenarioLlo(const Scenario& sc) {
  return sc.volume.size() > 4 && sc.volume.compare(sc.volume.size() - 4, 4, ".llo") == 0
             ? loadLlo(sc.volume, sc.spare_nodes, sc.spare_bricks)
             : encodeLlo(loadVolume(sc.volume, sc.source), sc.encode, nullptr, sc.spare_nodes, sc.spare_bricks);
}

RenderLoopConfig sceneRenderConfig(const Scenario& sc, const Llo::Meta& meta, bool headless, const Lighting& lighting,
                                   int width, int height) {
  RenderLoopConfig rc;
  rc.headless = headless;
  ViewSpec micro = sc.microscope, super = sc.supervisor;
  if (width > 0) {
    micro.width = width;
    micro.height = height;
  }
  rc.microscope = cameraFor(micro, meta);
  rc.supervisor = cameraFor(super, meta);
  rc.stereo_base_mm = micro.stereo_base_mm;
  rc.step_mm = stepMm({}, meta);
  // Operating: the surgical (opaque) transfer function where the scenario names one.
  ViewArgs va;
  va.tf = sc.microscope_tf.empty() ? sc.tf : sc.microscope_tf;
  rc.tf = makeTransferFunction(va);
  rc.lighting = lighting;
  rc.tool = sc.tool;
  rc.atlas_borders = sc.atlas_borders;
  rc.classification = sc.classification;
  if (sc.texture_budget_mb > 0) rc.texture_budget = size_t(sc.texture_budget_mb * 1048576.0);
  rc.tool_size = {sc.tool_radius_mm, sc.tool_shaft_radius_mm, sc.tool_shaft_length_mm};
  rc.worn_bricks = sc.spare_bricks;
  for (size_t i = 1; i < sc.tools.size(); ++i)
    rc.other_tools.push_back({sc.tools[i].kind, {sc.tools[i].radius_mm, sc.tools[i].shaft_radius_mm, sc.tools[i].shaft_length_mm}});
  return rc;
}

void toolsInto(HapticConfig& hc, const Scenario& sc, const Llo::Meta& meta) {
  hc.tools = int(std::max<size_t>(1, std::min(sc.tools.size(), kMaxTools)));
  for (int i = 0; i < hc.tools; ++i) hc.instruments[size_t(i)] = sc.tools[size_t(i)].spec;
  // For a device that reports no orientation, the shaft comes in beside the optics: up the
  // microscope's axis, leaning 12 degrees to the right of its picture, as a surgeon holds
  // an instrument under the microscope. Along the axis itself it would fill the view;
  // leaning further it would meet the walls of a bone window at the tumour's depth.
  const Camera micro = cameraFor(sc.microscope, meta);
  const glm::dvec3 f = micro.forward(), right = glm::normalize(glm::cross(f, micro.up));
  const double lean = 12.0 * 3.14159265358979323846 / 180.0;
  hc.tool_axis = glm::normalize(-f * std::cos(lean) + right * std::sin(lean));
  hc.worn_bricks = sc.spare_bricks;
}

Camera cameraFor(const ViewSpec& v, const Llo::Meta& meta) {
  return frameVolume(Projection::kPerspective, v.has_target ? std::optional(v.target_mm) : std::nullopt, v.azimuth_deg,
                     v.elevation_deg, v.distance_mm, v.fov_deg, {v.width, v.height}, meta);
}

FieldConfig fieldConfigFor(const Scenario& sc, int64_t period_ns) {
  FieldConfig fc = sc.bleeding;
  fc.period_s = double(period_ns) * 1e-9;
  return fc;
}

SimResult runSimulation(const SimOptions& o) {
  requireRealtime(o.realtime);  // before any thread (device or haptic) starts
  SimResult res;
  // Before any thread starts, so that the device threads and Mesa's workers inherit
  // the confinement and the haptic thread's CPU is left to it.
  res.cpus = planCpus(o.haptic_cpu, allowedCpus());
  const ConfineToOthers confine(res.cpus);
  useRenderCpus(res.cpus);
  // Take over: the scenario, tissues and LLO a recording had reached at the given time.
  std::optional<BranchPoint> branch;
  if (!o.take_over_from.empty()) branch = branchPoint(o.take_over_from, o.take_over_at_s);
  res.scenario = branch ? branch->scenario : loadScenario(o.scenario);
  const Scenario& sc = res.scenario;
  const TissueTable tissues = branch                ? branch->tissues
                              : sc.tissues.empty() ? TissueTable()
                                                   : TissueTable::load(sc.tissues);
  const std::string tf_path = sc.microscope_tf.empty() ? sc.tf : sc.microscope_tf;

  // One encode, two copies with the same spare pools: both replay the same edits.
  Llo haptic_llo = branch ? std::move(branch->llo) : loadScenarioLlo(sc);
  Llo render_llo = haptic_llo;
  const LabelCounts initial = branch ? branch->initial : countLabels(haptic_llo);
  const int e = haptic_llo.treeEdge();
  res.full_volume_bytes = size_t(e) * size_t(e) * size_t(e) * (haptic_llo.meta().has_labels ? 2 : 1);

  MouseInput mouse;
  const glm::dvec3 extent = glm::dvec3(haptic_llo.meta().dims) * haptic_llo.meta().spacing_mm;
  std::unique_ptr<Probe> probe = makeProbe(o, sc, extent, mouse);
  auto* sim = dynamic_cast<SimProbe*>(probe.get());  // before the panel wraps it
  auto* replay = dynamic_cast<ReplayProbe*>(probe.get());
  if (sc.gpio.any()) probe = withGpioPanel(std::move(probe), sc.gpio, o.open_gpio_line);
  std::unique_ptr<MicroscopePedals> pedals = sc.gpio.anyPedal() ? microscopePedals(sc.gpio, o.open_gpio_line) : nullptr;
  // The backend's device thread feeds the haptic thread: one step below it.
  if (o.realtime.enable) probe->setDeviceThreadPriority(std::max(1, o.realtime.priority - 1));
  probe->open();
  res.probe_name = probe->capabilities().name;
  res.force_from_contact_model = !probe->capabilities().has_force();

  SceneBuffer buffer;
  HapticConfig hc;
  hc.realtime = o.realtime;
  hc.realtime.cpu = res.cpus.haptic_cpu;
  hc.spin_ns = o.spin_ns;
  toolsInto(hc, sc, haptic_llo.meta());
  if (branch) {
    hc.has_start_tool = true;  // the tool goes on from where it was at the branch
    hc.start_tool_mm = branch->tool_mm;
  }
  hc.blackbox_ticks = size_t(sc.blackbox_seconds * 1e9 / double(hc.period_ns) + 0.5);
  hc.field_step_ticks = sc.bleeding.enabled ? sc.bleeding.step_ticks : 0;
  HapticLoop haptic(*probe, haptic_llo, tissues, buffer, hc);
  BlackBoxDumper dumper(haptic.blackbox(), o.output_dir, o.on_note);
  dumper.listenForSignal();
  const glm::dvec3 sp0 = haptic_llo.meta().spacing_mm;
  MetricsAccumulator metrics(tissues, initial, sp0.x * sp0.y * sp0.z, sc.scoring);
  haptic.measureInto(&metrics);
  SessionControl own_control;
  SessionControl& control = o.control ? *o.control : own_control;

  // The recording: its file and metadata now (a bad path stops the run before it
  // starts), the recorder thread from just before the haptic thread.
  std::unique_ptr<SessionTickRing> record_ring;
  std::unique_ptr<SessionWriter> writer;
  std::unique_ptr<Recorder> recorder;
  if (!o.record_path.empty()) {
    SessionMeta meta = sessionMeta(o, sc, tf_path, *probe, haptic_llo, lloChecksum(haptic_llo));
    if (branch) {
      // What the branch's own recording holds, so that a replay can follow it back.
      const SessionMeta& from = branch->meta;
      meta.scenario_path = from.scenario_path;
      meta.scenario_json = from.scenario_json;
      meta.config_dir = from.config_dir;
      meta.tissues_path = from.tissues_path;
      meta.tissues_json = from.tissues_json;
      meta.instruments_path = from.instruments_path;
      meta.instruments_json = from.instruments_json;
      meta.tf_path = from.tf_path;
      meta.tf_json = from.tf_json;
      meta.branched_from = std::filesystem::absolute(o.take_over_from).string();
      meta.branched_at_s = o.take_over_at_s;
    }
    meta.period_ns = hc.period_ns;
    meta.start_monotonic_ns = monotonicNs();
    writer = std::make_unique<SessionWriter>(o.record_path, meta);
    record_ring = std::make_unique<SessionTickRing>(kRecordRingTicks);
    haptic.recordInto(record_ring.get(), meta.start_monotonic_ns);
    recorder = std::make_unique<Recorder>(*record_ring, *writer,
                                          RecorderConfig{.tissues = &tissues, .stall_until_ns = o.record_stall_until_ns, .tool_names = toolNames(sc)});
  }

  // A reset goes back to the scan as the session began, on both copies.
  const Llo reset_llo = haptic_llo;
  if (!haptic_llo.sameShape(reset_llo)) throw InputError(sc.file, "the scan's LLO cannot be reset in place");
  haptic.resetFrom(&reset_llo);
  res.initial_llo_checksum = lloChecksum(reset_llo);
  // The operating field: its thread follows the same edits on its own copy.
  std::unique_ptr<FieldLoop> field;
  if (sc.bleeding.enabled) {
    field = std::make_unique<FieldLoop>(buffer, reset_llo, tissues, fieldConfigFor(sc, hc.period_ns), sc.spare_bricks);
  }
  SpscRing<LiveSnapshot> live_ring(256);
  haptic.publishLiveInto(&live_ring);

  ControlQueue own_queue;
  ControlQueue& queue = o.controls ? *o.controls : own_queue;
  RenderLoopConfig rc = sceneRenderConfig(sc, render_llo.meta(), o.headless, o.lighting, o.render_width, o.render_height);
  rc.mouse = o.device == "mouse" ? &mouse : nullptr;
  rc.stall_until_ns = o.stall_until_ns;
  rc.incremental = o.incremental;
  if (o.texture_budget_mb > 0) rc.texture_budget = size_t(o.texture_budget_mb * 1048576.0);
  rc.display = withOverrides(sc.display, o.display);
  rc.convergence_mm = sc.convergence_mm;
  rc.phase_timing = o.phase_timing;
  const double frame_rate_hz = o.frame_rate_hz > 0.0 ? o.frame_rate_hz : sc.frame_rate_hz;
  rc.hz = frame_rate_hz;
  res.frame_rate_hz = frame_rate_hz;
  rc.governor = o.governor;
  rc.governor.budget_ms = 1000.0 / frame_rate_hz;
  rc.reset_llo = &reset_llo;
  rc.controls = &queue;
  rc.field = field ? &field->picture() : nullptr;
  // The labels the scan holds, for the console's hide and show.
  SessionUiConfig uc;
  uc.tissues = &tissues;
  for (int l = 1; l < 256; ++l)
    if (initial[size_t(l)] > 0) uc.labels.push_back(uint8_t(l));
  uc.warn_distance_mm = o.warn_distance_mm >= 0.0 ? o.warn_distance_mm : sc.warn_distance_mm;
  uc.trainee = o.trainee;
  uc.scenario = sc.name;
  uc.tool_names = toolNames(sc);
  SessionUi ui(uc, queue);
  if (!o.headless) rc.content = &ui;
  uint32_t critical_mask = 0;
  for (uint8_t l : uc.labels)
    if (tissues[l].critical) critical_mask |= labelBit(l);
  RenderLoop render(render_llo, tissues, buffer, rc);

  if (!sim && !replay && o.seconds <= 0.0 && o.headless)
    throw InputError("--seconds", "a headless run with a real device needs a duration");
  const glm::dvec3 sp = render_llo.meta().spacing_mm;
  const double voxel_mm3 = sp.x * sp.y * sp.z;
  LiveFigures live;
  live.total_seconds = o.seconds > 0.0                     ? o.seconds
                       : sim && !o.loop_script && o.headless  ? sim->script().duration_s()
                       : replay && !o.loop_script             ? replay->durationSeconds()
                                                              : 0.0;
  std::chrono::steady_clock::time_point t0;  // the session's start: when the haptic loop starts
  double last_report = -1.0, last_health = -1.0;
  const std::string shot_dir = o.screenshot_dir.empty() ? (o.output_dir.empty() ? "." : o.output_dir) : o.screenshot_dir;
  int shots = 0;
  uint8_t tool_in_hand = 0;
  FrameView fv;
  std::vector<LiveSnapshot> snaps;
  snaps.reserve(256);
  LiveSnapshot last_snap;
  SessionHealth health;
  health.recording = recorder != nullptr;
  uint64_t frames_at_health = 0;
  // What each command does; keys, the console, pedals and tests all come here.
  auto apply = [&](const ControlCommand& c, double s) {
    const auto note = [&](const char* kind, uint8_t l) {
      if (recorder)
        recorder->noteEvent(int64_t(s * 1e9), haptic.ticksLive(), kind, std::to_string(l) + " " + tissues[l].name);
    };
    switch (c.what) {
      case Command::kTogglePause: control.paused.store(!control.paused.load()); break;
      case Command::kReset: (void)haptic.requestReset(); break;
      case Command::kToggleLabel: {
        if (c.label <= 0 || c.label > 255) break;
        const uint8_t l = uint8_t(c.label);
        const bool show = !render.labelVisible(l);
        render.setLabelVisible(l, show);
        note(show ? "show" : "hide", l);
        break;
      }
      case Command::kShowAll:
        for (int l = 1; l < 256; ++l)
          if (!render.labelVisible(uint8_t(l))) {
            render.setLabelVisible(uint8_t(l), true);
            note("show", uint8_t(l));
          }
        break;
      case Command::kNextTool:
        tool_in_hand = uint8_t((tool_in_hand + 1) % std::max<size_t>(1, sc.tools.size()));
        haptic.setTool(tool_in_hand);
        break;
      case Command::kToggleFullscreen: render.toggleFullscreen(c.label); break;
      case Command::kToggleHelp: ui.toggleHelp(); break;
      case Command::kToggleHud: ui.toggleHud(); break;
      case Command::kScreenshot: {
        char b[32];
        std::snprintf(b, sizeof b, "/shot-%03d-", ++shots);
        render.requestScreenshot(shot_dir + b);
        break;
      }
      case Command::kBlackBoxDump: haptic.blackbox().requestDump(); break;
      case Command::kToggleIrrigation:
        haptic.setIrrigating(!haptic.irrigating());
        if (recorder) recorder->noteEvent(int64_t(s * 1e9), haptic.ticksLive(), haptic.irrigating() ? "irrigate" : "irrigate off", "");
        break;
      default: render.applyView(c); break;
    }
  };
  // The instruments' sound: on by default in a window, off headless; the WAV is opened
  // here, so that a path that cannot be written stops the run before it starts.
  if (o.audio != "auto" && o.audio != "on" && o.audio != "off")
    throw InputError("--audio", "'" + o.audio + "' is not on, off or auto");
  const bool audio_live = o.audio == "on" || (o.audio == "auto" && !o.headless);
  LatestValue<SoundParams> sound_params;
  LatestValue<double> vessel_mm;
  std::unique_ptr<SoundThread> sound;
  if (audio_live || !o.audio_out.empty()) {
    SoundSettings ss;
    ss.synth = sc.audio;
    ss.live = audio_live;
    ss.wav_path = o.audio_out;
    ss.warn_distance_mm = uc.warn_distance_mm;
    ss.alsoft_conf = configPath("alsoft.conf");
    sound = std::make_unique<SoundThread>(ss, sound_params, vessel_mm);
  }
  // The windows (or the headless context) first: a display that cannot give them stops
  // the run before any thread starts.
  render.open();
  if (recorder) recorder->start();
  if (sound) {
    haptic.publishSoundInto(&sound_params, monotonicNs());
    if (field) haptic.soundFluidFrom(&field->suctionInFluid());
    sound->start();
    if (!sound->report().warning.empty() && o.on_note) o.on_note("audio: " + sound->report().warning);
  }
  if (field) field->start();
  haptic.start();
  // --seconds counts from here: opening the windows and making the textures (seconds
  // for a large scan under a sanitizer) is not session time.
  t0 = std::chrono::steady_clock::now();
  // Whatever throws from here on, the haptic thread stops before the rings, metrics and
  // snapshots it writes to go out of scope.
  struct StopOnUnwind {
    HapticLoop& h;
    FieldLoop* f;
    ~StopOnUnwind() {
      h.stop();
      if (f) f->stop();
    }
  } stop_on_unwind{haptic, field.get()};
  res.realtime_warning = haptic.stats().realtime.warning;  // written before running_ was set
  render.run([&] {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    (void)dumper.poll();
    fv.frame++;
    fv.seconds = s;
    fv.edits_sent = buffer.editsSent();
    fv.edits_applied = render.stats().edits_applied;
    fv.resets = haptic.resetsDone();
    fv.paused = control.paused.load();
    if (o.on_frame) o.on_frame(fv, queue);
    if (pedals) {
      const uint8_t p = pedals->poll();
      if (p & MicroscopePedals::kZoomIn) queue.push({Command::kZoom, 0, 1.0 / kZoomStep});
      if (p & MicroscopePedals::kZoomOut) queue.push({Command::kZoom, 0, kZoomStep});
      if (p & MicroscopePedals::kFocusIn) queue.push({Command::kFocus, 0, kFocusStepMm});
      if (p & MicroscopePedals::kFocusOut) queue.push({Command::kFocus, 0, -kFocusStepMm});
    }
    for (const ControlCommand& c : queue.take()) apply(c, s);
    // The script changes instruments where the surgeon would (the drill for the bone,
    // the aspirator for the tumour), as the T key does.
    if (sim) {
      const int want = sim->scriptedTool(monotonicNs());
      if (want >= 0 && size_t(want) < sc.tools.size() && want != tool_in_hand) {
        tool_in_hand = uint8_t(want);
        haptic.setTool(tool_in_hand);
      }
    }
    haptic.setPaused(control.paused.load(std::memory_order_relaxed));
    snaps.clear();
    LiveSnapshot snap;
    while (live_ring.tryPop(snap)) snaps.push_back(snap);
    if (!snaps.empty()) last_snap = snaps.back();
    // The vessel's distance, for the HUD's warning and the proximity tone.
    double near_mm = -1.0;
    if (!o.headless || sound) {
      const glm::dvec3 tip(last_snap.tool_mm[0], last_snap.tool_mm[1], last_snap.tool_mm[2]);
      near_mm = distanceToLabels(render_llo, tip, critical_mask, 2.0 * uc.warn_distance_mm + 1.0);
      if (sound) vessel_mm.publish(near_mm);
    }
    if (!o.headless) {
      if (s - last_health >= 1.0) {
        health.fps = last_health < 0.0 ? 0.0 : double(render.stats().frames - frames_at_health) / (s - last_health);
        frames_at_health = render.stats().frames;
        last_health = s;
        health.period_error_p99_us = haptic.periodErrorQuantileLive(0.99);
      }
      // Lost where it can happen: the haptic side's pools, and the render side's gaps in
      // the stream (a record the buffer refused among them) and records its copy could
      // not hold.
      health.edits_lost = render.stats().edits_lost + haptic.editsLostLive();
      health.recording_dropped = haptic.recordDropped();
      health.render_scale = render.stats().render_scale;
      health.field = field != nullptr;
      if (field) (void)field->metricsLive(health.field_metrics);
      ui.update(snaps, near_mm, health, render.transferFunction(), render.microscope().projection);
    }
    if (o.on_progress && s - last_report >= 0.1) {
      last_report = s;
      live.seconds = s;
      live.edits = buffer.editsSent();
      live.tumour_removed_fraction = computeScore(render.stats().removed, initial, tissues, voxel_mm3).tumour_removed_fraction;
      live.period_error_p99_us = haptic.periodErrorQuantileLive(0.99);
      o.on_progress(live);
    }
    if (o.picture_at_s >= 0.0 && res.picture_at.width == 0 && s >= o.picture_at_s) {
      res.picture_at = render.snapshot(render.microscope());  // as of the last frame's edits and field
    }
    if (o.seconds > 0.0) return s < o.seconds;
    if (sim) return !sim->finished(monotonicNs());
    if (replay) return !replay->finished();
    return true;
  });
  haptic.stop();
  if (field) {
    field->stop();  // applies what the haptic thread left in the ring: the field ends where the session did
    res.field = true;
    res.field_metrics = field->field().metrics();
    res.field_sources = field->field().sources();
    res.field_history = field->field().history();
    res.field_checksum = field->field().checksum();
    res.field_records = field->records();
    res.field_lost = buffer.fieldLost();
    res.field_step_p50_us = field->stepUs().quantile(0.5);
    res.field_step_p99_us = field->stepUs().quantile(0.99);
  }
  if (sound) {
    sound->stop();
    res.sound = true;
    res.sound_report = sound->report();
  }
  res.llo_checksum = lloChecksum(haptic_llo);
  res.resets = haptic.resetsDone();
  (void)dumper.poll();  // a fault in the last frame
  res.blackbox_files = dumper.files();
  render.drain();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.haptic = haptic.stats();
  res.render = render.stats();
  res.edits_sent = buffer.editsSent();
  res.edits_applied = res.render.edits_applied;
  // Pools full on either side, records never delivered (a gap in the sequence, which
  // also covers one the buffer refused), and any still undelivered after the drain.
  res.edits_lost = res.render.edits_lost + res.haptic.edits_pool_full +
                   (res.edits_sent > res.edits_applied ? res.edits_sent - res.edits_applied : 0);
  res.score = computeScore(res.render.removed, initial, tissues, voxel_mm3);
  res.metrics = metrics.total();
  if (res.field) addBloodLoss(res.metrics, res.field_metrics.blood_loss_ml, sc.scoring);
  res.metric_windows = metrics.windows();
  res.voxel_mm3 = voxel_mm3;
  res.score.score = res.metrics.composite;
  for (int l = 0; l < kMetricLabels; ++l) res.tissue_names.push_back(tissues[uint8_t(l)].name);
  if (recorder) {
    recorder->stop();  // drains what the haptic thread left in the ring
    const RecorderStats& rs = recorder->stats();
    RecordingInfo info;
    info.path = o.record_path;
    info.ticks_written = rs.ticks_written;
    info.dropped_ticks = haptic.recordDropped();
    info.events = rs.events_written;
    info.recorder_cpu_seconds = rs.cpu_seconds;
    info.max_write_ms = rs.max_write_ms;
    info.error = rs.error;
    SessionSummary sum;
    sum.ticks = res.haptic.ticks;
    sum.recorded_ticks = rs.ticks_written;
    sum.dropped_ticks = info.dropped_ticks;
    sum.final_llo_checksum = res.llo_checksum;
    sum.seconds = res.seconds;
    sum.score = res.score.score;
    sum.tumour_removed_fraction = res.score.tumour_removed_fraction;
    sum.healthy_removed_mm3 = res.score.healthy_removed_mm3;
    sum.approach_removed_mm3 = res.score.approach_removed_mm3;
    sum.edits_sent = res.edits_sent;
    sum.ended_utc = utcNowIso();
    sum.final_field_checksum = res.field_checksum;
    sum.blood_loss_ml = res.field_metrics.blood_loss_ml;
    if (info.error.empty()) {
      writer->close(sum);
      info.checksum = fileChecksum(o.record_path);
      std::error_code ec;
      info.file_bytes = std::filesystem::file_size(o.record_path, ec);
    }
    res.recording = info;
  }
  if (!o.headless && !o.screenshot_dir.empty()) {
    std::filesystem::create_directories(o.screenshot_dir);
    render.screenshotNow(o.screenshot_dir + "/");
  }
  res.screenshots = render.screenshotFiles();
  if (Screens* sc_win = render.screens()) {
    res.window_sizes = sc_win->windowSizes();
    res.window_positions = sc_win->windowPositions();
    res.window_titles = sc_win->titles();
  }
  res.render_llo_checksum = lloChecksum(render_llo);
  res.microscope_live = render.finishFrame();
  res.microscope_camera = render.microscope();
  res.microscope = render.snapshot(render.microscope());  // the view as the trainee left it (zoomed, moved)
  res.supervisor = render.snapshot(rc.supervisor);
  res.texture_bytes = render.textureBytes();
  res.texture_budget = render.textureBudget();
  res.paged = render.paged();
  res.bricks_paged_in = render.bricksPagedIn();
  res.bricks_evicted = render.bricksEvicted();
  res.proxies = render.proxiesName();
  res.classification = render.classificationName();
  res.lod_levels = render.lodLevels();
  res.detail_level = render.detailLevel();
  res.eyes_max_level = render.stats().eyes_max_level;
  res.supervisor_max_level = render.stats().supervisor_max_level;
  return res;
}

}  // namespace microsim
