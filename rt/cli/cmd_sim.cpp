// microsim run / timing: the simulator itself, and its timing test.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "render/image.h"
#include "rt/cli/cli_common.h"
#include "rt/cli/metrics_json.h"
#include "rt/cli/progress.h"
#include "rt/cli/session_results.h"
#include "rt/sim/view_setup.h"
#include "rt/sim/simulator.h"
#include "rt/cli/timing_report.h"
#include "scene/error.h"

namespace microsim::cli {
namespace {


nlohmann::json quantiles(const Histogram& h) {
  return {{"p50", h.quantile(0.5)}, {"p99", h.quantile(0.99)}, {"p999", h.quantile(0.999)}, {"max", h.max()}};
}

RealtimeSettings realtimeFrom(const std::string& mode) {
  RealtimeSettings s;
  if (mode == "off") s.enable = false;
  else if (mode == "enforce") s.enforce = true;
  else if (mode != "on") throw InputError("--realtime", "'" + mode + "' is not on, off or enforce");
  return s;
}

nlohmann::json usage(const ThreadUsage& u) {
  return {{"minor_faults", u.minor_faults},
          {"major_faults", u.major_faults},
          {"voluntary_switches", u.voluntary_switches},
          {"involuntary_switches", u.involuntary_switches}};
}

nlohmann::json lateTicks(const LateTicks& l) {
  return {{"over_us", double(LateTicks::kLateNs) * 1e-3},
          {"in_sleep", l.in_sleep},
          {"in_spin", l.in_spin},
          {"other", l.other},
          {"max_spin_gap_us", double(l.max_spin_gap_ns) * 1e-3}};
}

nlohmann::json recording(const SimResult& r) {
  if (!r.recording) return nullptr;
  const RecordingInfo& i = *r.recording;
  return {{"path", i.path},
          {"checksum", i.checksum},
          {"ticks", i.ticks_written},
          {"dropped_ticks", i.dropped_ticks},
          {"events", i.events},
          {"file_bytes", i.file_bytes},
          {"bytes_per_minute", r.seconds > 0 ? double(i.file_bytes) * 60.0 / r.seconds : 0.0},
          {"recorder_cpu_seconds", i.recorder_cpu_seconds},
          {"max_write_ms", i.max_write_ms},
          {"error", i.error}};
}

// The recording's outcome, on its own lines; the exit status when it failed.
int recordingStatus(const SimResult& r, bool print) {
  if (!r.recording) return kExitOk;
  const RecordingInfo& i = *r.recording;
  if (print) {
    std::printf("recording: %s, %llu ticks, %llu dropped, %.1f MB\n", i.path.c_str(), (unsigned long long)i.ticks_written,
                (unsigned long long)i.dropped_ticks, double(i.file_bytes) * 1e-6);
  }
  if (!i.error.empty()) {
    std::fprintf(stderr, "microsim: error: the recording stopped: %s\n", i.error.c_str());
    return kExitFailure;
  }
  if (i.dropped_ticks)
    std::fprintf(stderr, "microsim: warning: %llu ticks were dropped from the recording %s (the disk fell behind); "
                 "its replay cannot be exact\n", (unsigned long long)i.dropped_ticks, i.path.c_str());
  return kExitOk;
}

nlohmann::json windowsJson(const SimResult& r) {
  nlohmann::json w = nlohmann::json::array();
  const char* names[] = {"microscope", "console"};
  for (size_t i = 0; i < r.window_sizes.size() && i < 2; ++i)
    w.push_back({{"window", names[i]},
                 {"title", i < r.window_titles.size() ? r.window_titles[i] : ""},
                 {"width", r.window_sizes[i].x},
                 {"height", r.window_sizes[i].y},
                 {"x", i < r.window_positions.size() ? r.window_positions[i].x : 0},
                 {"y", i < r.window_positions.size() ? r.window_positions[i].y : 0}});
  return w;
}

// The tray, what each instrument removed, the material removed per tissue (whole and
// partial voxels), and the passivity observer's energy.
nlohmann::json instrumentsJson(const SimResult& r) {
  const HapticStats& h = r.haptic;
  nlohmann::json tray = nlohmann::json::array();
  for (size_t i = 0; i < r.scenario.tools.size() && i < size_t(kMaxTrayTools); ++i) {
    const ToolSpec& t = r.scenario.tools[i];
    tray.push_back({{"name", t.name},
                    {"law", instrumentLawName(t.spec.law)},
                    {"radius_mm", t.spec.tip_radius_mm},
                    {"removed_mm3", h.removed.by_tool[i] * r.voxel_mm3}});
  }
  nlohmann::json per_tissue = nlohmann::json::object();
  for (size_t l = 0; l < r.tissue_names.size(); ++l)
    if (h.removed.material[l] > 0.0) per_tissue[r.tissue_names[l]] = h.removed.material[l] * r.voxel_mm3;
  return {{"tray", tray},
          {"material_removed_mm3", per_tissue},
          {"passivity_j", {{"final", h.passivity_j}, {"min", h.passivity_min_j}}}};
}

nlohmann::json soundJson(const SimResult& r) {
  if (!r.sound) return nullptr;
  const SoundReport& a = r.sound_report;
  return {{"played", a.played},          {"device", a.device},
          {"warning", a.warning},        {"wav", a.wav_path},
          {"wav_seconds", double(a.wav_samples) / double(SoundThread::kSampleRate)},
          {"blocks", a.blocks},          {"underruns", a.underruns},
          {"latency_ms", {{"p50", a.latency_p50_ms}, {"p99", a.latency_p99_ms}, {"max", a.latency_max_ms}, {"device", a.device_latency_ms}}}};
}

// The frame-time governor's record (windows): null headless.
nlohmann::json governorJson(const RenderStats& r) {
  const FrameGovernor::Stats& g = r.governor;
  if (g.frames == 0) return nullptr;
  nlohmann::json frames_at = nlohmann::json::object();
  for (int k = 0; k <= 16; ++k)
    if (g.histogram[k]) frames_at[std::to_string(double(k) / 16.0).substr(0, 6)] = g.histogram[k];
  return {{"on", r.governed},
          {"scale_p50", g.p50()},
          {"scale_min", g.min_scale},
          {"frames_at_floor", g.at_floor},
          {"floor_warning", r.floor_warning},
          {"changes", g.changes},
          {"settles", g.settles},
          {"settle_s", g.last_change_to_settle_s},
          {"frames_at_scale", frames_at}};
}

nlohmann::json report(const SimResult& r) {
  const HapticStats& h = r.haptic;
  nlohmann::json faults = nlohmann::json::object();
  for (int s = 2; s < int(kIoStatusCount); ++s)
    faults[ioStatusName(IoStatus(s))] = {{"episodes", h.fault_episodes[size_t(s)]}, {"ticks", h.fault_ticks[size_t(s)]}};
  return {{"scenario", r.scenario.file},
          {"volume", r.scenario.volume},
          {"probe", r.probe_name},
          {"seconds", r.seconds},
          {"haptic_ticks", h.ticks},
          {"haptic_overruns", h.overruns},
          {"haptic_allocations_after_start", h.allocations_after_start},
          {"period_error_us", quantiles(h.period_error_us)},
          {"work_us", {{"p50", h.work_us.quantile(0.5)}, {"p99", h.work_us.quantile(0.99)}, {"max", h.work_us.max()}}},
          {"io_us", {{"p50", h.io_us.quantile(0.5)}, {"p99", h.io_us.quantile(0.99)}, {"max", h.io_us.max()}}},
          {"late_ticks_over_1ms", h.period_error_us.countAbove(1000.0)},
          {"edits_sent", r.edits_sent},
          {"edits_applied", r.edits_applied},
          {"edits_lost", r.edits_lost},
          {"cuts_paused_ring_full", h.cuts_paused_ring_full},
          {"pool_full", h.pool_full},
          {"device_faults", faults},
          {"frames", r.render.frames},
          {"late_frames", r.render.late_frames},
          {"frame_ms", {{"p50", percentile(r.render.frame_ms, 0.5)}, {"p99", percentile(r.render.frame_ms, 0.99)}}},
          {"incremental_frames", r.render.incremental_frames},
          {"redrawn_pixel_fraction", r.render.redrawn_pixel_fraction},
          {"governor", governorJson(r.render)},
          {"cut_to_photon_ms", {{"p50", percentile(r.render.cut_to_photon_ms, 0.5)}, {"p99", percentile(r.render.cut_to_photon_ms, 0.99)}}},
          {"audio", soundJson(r)},
          {"bytes_uploaded_for_cuts", r.render.bytes_uploaded_for_cuts},
          {"bytes_uploaded_per_cut", r.edits_applied ? double(r.render.bytes_uploaded_for_cuts) / double(r.edits_applied) : 0.0},
          {"bytes_uploaded_per_cut_frame",
           r.render.frames_with_cuts ? double(r.render.bytes_uploaded_for_cuts) / double(r.render.frames_with_cuts) : 0.0},
          {"upload_calls_for_cuts", r.render.upload_calls_for_cuts},
          {"upload_calls_per_cut_frame",
           r.render.frames_with_cuts ? double(r.render.upload_calls_for_cuts) / double(r.render.frames_with_cuts) : 0.0},
          {"full_volume_bytes", r.full_volume_bytes},
          {"texture_bytes", r.texture_bytes},
          {"texture",
           {{"budget_bytes", r.texture_budget},
            {"paged", r.paged},
            {"bricks_paged_in", r.bricks_paged_in},
            {"bricks_evicted", r.bricks_evicted},
            {"frames_with_missing_bricks", r.render.frames_with_missing_bricks},
            {"bricks_missing_last_frame", r.render.bricks_missing_last_frame}}},
          {"renderer",
           {{"proxies", r.proxies},
            {"classification", r.classification},
            {"lod",
             {{"levels", r.lod_levels},
              {"detail_level", r.detail_level},
              {"eyes_max_level", r.eyes_max_level},
              {"supervisor_max_level", r.supervisor_max_level}}}}},
          {"blackbox_dumps", r.blackbox_files},
          {"realtime",
           {{"fifo", h.realtime.fifo},
            {"mlock", h.realtime.locked},
            {"pinned", h.realtime.pinned},
            {"haptic_cpu", r.cpus.haptic_cpu},
            {"other_cpus", r.cpus.others},
            {"warning", h.realtime.warning}}},
          {"haptic_thread", usage(h.usage)},
          {"llo_checksum", r.llo_checksum},
          {"render_llo_checksum", r.render_llo_checksum},
          {"initial_llo_checksum", r.initial_llo_checksum},
          {"resets", r.resets},
          {"fps", r.seconds > 0.0 ? double(r.render.frames) / r.seconds : 0.0},
          {"frame_rate_hz", r.frame_rate_hz},
          {"supervisor_frames", r.render.supervisor_frames},
          {"windows", windowsJson(r)},
          {"screenshots", r.screenshots},
          {"metrics", metricsJson(r.metrics, r.tissue_names, r.force_from_contact_model)},
          {"metric_windows", metricWindowsJson(r.metric_windows, r.tissue_names)},
          {"instruments", instrumentsJson(r)},
          {"bleeding", r.field ? fieldJson(r.field_metrics, r.field_sources, r.field_checksum, r.tissue_names, r.field_history) : nullptr},
          {"field_thread",
           r.field ? nlohmann::json{{"records", r.field_records},
                                    {"records_lost", r.field_lost},
                                    {"step_us", {{"p50", r.field_step_p50_us}, {"p99", r.field_step_p99_us}}}}
                   : nlohmann::json(nullptr)},
          {"recording", recording(r)},
          {"late_ticks", lateTicks(h.late)},
          {"score",
           {{"tumour_removed_fraction", r.score.tumour_removed_fraction},
            {"tumour_removed_mm3", r.score.tumour_removed_mm3},
            {"healthy_removed_mm3", r.score.healthy_removed_mm3},
            {"approach_removed_mm3", r.score.approach_removed_mm3},
            {"score", r.score.score}}}};
}

// Spinning the last 500 µs before each haptic deadline trades half of one core for
// wake-up latency. Since the microscope view is redrawn incrementally the render
// thread leaves the CPUs idle for much of each period, and an idle vCPU on these VMs
// wakes late: with 150 µs the period error p99 was 59-640 µs, with 500 µs 2-35 µs
// (docs/BENCHMARKS.md). A dedicated haptic core is what a real installation gives it.
constexpr double kDefaultSpinUs = 500.0;

// The run's live figures, as its progress line shows them.
std::string liveFigures(uint64_t edits, double tumour_fraction, double p99_us) {
  char b[160];
  std::snprintf(b, sizeof b, "edits %llu, tumour removed %.1f %%, period error p99 %.0f us", (unsigned long long)edits,
                100.0 * tumour_fraction, p99_us);
  return b;
}

int64_t spinNs(double us) {
  if (us < 0.0 || us > 900.0) throw InputError("--spin-us", "must be in 0..900");
  return int64_t(us * 1000.0);
}

constexpr const char* kHapticCpuHelp =
    "auto (default: with 4+ CPUs the haptic thread alone on the highest, all other threads on the rest), off, or a CPU number";

// The windows' options, shared by run and timing --window.
struct WindowArgs {
  DisplayOverrides d;
  std::string screenshot, governor = "on";
  double warn_mm = -1.0, min_render_scale = 0.25, frame_rate = 0.0;  // 0: the scenario's
  void add(CLI::App* app) {
    app->add_option("--layout", d.layout, "dual (default: microscope and console windows) or single (one window)");
    app->add_option("--stereo", d.stereo, "the microscope window: sbs (stereoscope, default), anaglyph, quad or mono");
    app->add_option("--eye-size", d.eye_size, "each eye's view WxH in the window (default 640x640)");
    app->add_option("--console-size", d.console_size, "the supervisor console WxH (default 1280x720)");
    app->add_option("--microscope-monitor", d.microscope_monitor, "put the microscope window on monitor N (from 0)");
    app->add_option("--console-monitor", d.console_monitor, "put the console on monitor N (from 0)");
    app->add_option("--fullscreen", d.fullscreen, "microscope, console, both or none (default none)");
    app->add_flag("--no-hud", d.no_hud, "no HUD and no console panels: the views alone");
    app->add_option("--render-scale", d.render_scale,
                    "render the eyes at this fraction of their window size, scaled up (0.25..1; default 0.5 on llvmpipe, 1 on a GPU)");
    app->add_option("--governor", governor,
                    "on (default): the eyes' render scale follows the frame's cost, to hold --frame-rate, and the picture "
                    "refines to full quality when nothing changes; off: the fixed --render-scale");
    app->add_option("--min-render-scale", min_render_scale, "the governor's floor (0.0625..1, default 0.25)");
    app->add_option("--frame-rate", frame_rate,
                    "the render loop's rate and the governor's budget [Hz] (10..240; default the scenario's display.frame_rate_hz, 30)");
    app->add_option("--screenshot", screenshot, "at the end, write DIR/microscope.png and DIR/console.png (F12: any time)");
    app->add_option("--warn-distance", warn_mm, "HUD: warn when the tool tip is this near the vessel [mm]");
  }
  void apply(SimOptions& o) const {
    if (governor != "on" && governor != "off") throw InputError("--governor", "must be on or off, not '" + governor + "'");
    if (!(min_render_scale >= 0.0625 && min_render_scale <= 1.0)) throw InputError("--min-render-scale", "must be in 0.0625..1");
    if (frame_rate != 0.0 && !(frame_rate >= 10.0 && frame_rate <= 240.0))
      throw InputError("--frame-rate", "must be in 10..240 Hz");
    o.governor.enabled = governor == "on";
    o.governor.min_scale = min_render_scale;
    o.frame_rate_hz = frame_rate;
    o.display = d;
    o.screenshot_dir = screenshot;
    o.warn_distance_mm = warn_mm;
  }
};

// The probe a session runs with and where its ticks are recorded: run's and timing's.
struct DeviceArgs {
  std::string device = "sim", device_config, device_path, firmware, record;
  void add(CLI::App* c, const std::string& device_help, const std::string& record_help) {
    c->add_option("--device", device, device_help);
    c->add_option("--record", record, record_help);
    c->add_option("--device-config", device_config, "hid/usb/falcon: device config (config/devices/*.json)");
    c->add_option("--firmware", firmware, "falcon: firmware image to load at power-up (overrides the config)");
    c->add_option("--device-path", device_path, "hid: hidraw node (default: the first device the mapping matches)");
  }
  void apply(SimOptions& o) const {
    o.device = device;
    o.device_config = device_config;
    o.device_path = device_path;
    o.firmware = firmware;
    o.record_path = record;
  }
};

struct RunArgs {
  WindowArgs windows;
  DeviceArgs dev;
  std::string scenario, probe_script, output, realtime = "on", size, haptic_cpu = "auto", take_over, audio = "auto",
      audio_out;
  bool headless = false, json = false, full_frames = false, quiet = false;
  double seconds = 0.0, spin_us = kDefaultSpinUs, at = -1.0;
  double texture_budget_mb = 0.0;  // 0: the scenario's
  ResultsArgs results;
};

// A session run and its row in the results database.
struct StoredRun {
  SimResult res;
  SessionRow stored;
  nlohmann::json resultsJson(const ResultsDb& db) const {
    return {{"database", db.target()}, {"session", stored.id}, {"trainee", stored.trainee}};
  }
};

// Runs the session with its notes and progress on `progress`, and stores its row.
StoredRun runAndStore(SimOptions& o, Progress& progress, ResultsDb& db, const ResultsArgs& results,
                      const std::string& started) {
  o.on_note = [&progress](const std::string& line) { progress.note(line); };
  StoredRun run{runSimulation(o), {}};
  const SimResult& res = run.res;
  progress.finish(res.seconds, liveFigures(res.edits_sent, res.score.tumour_removed_fraction,
                                           res.haptic.period_error_us.quantile(0.99)));
  run.stored = storeSession(db, results, o, res, started);
  return run;
}

}  // namespace

void addSimCommands(CLI::App& app, Runner& run) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* r = app.add_subcommand("run", "run the simulator: 1 kHz haptics, cutting, 30 Hz microscope rendering");
  r->add_option("--scenario", a->scenario, "scenario JSON (default config/scenarios/craniotomy.json)");
  a->dev.add(r,
             "sim (scripted probe), mouse, hid, usb, falcon, falcon-emulator or replay:FILE (a recording's motion) "
             "(default sim)",
             "record every haptic tick to FILE (HDF5; see docs/FORMATS.md), for replay");
  r->add_option("--take-over", a->take_over,
                "go on live from where a recording was at --at T (its scenario; the new recording names its origin)");
  r->add_option("--at", a->at, "with --take-over: the recording's session time to go on from [s]");
  r->add_option("--probe-script", a->probe_script, "override the scenario's probe script");
  r->add_flag("--headless", a->headless, "no window: EGL offscreen, the simulated probe follows its script");
  r->add_option("--seconds", a->seconds, "stop after N seconds (default: when the script ends)");
  r->add_option("--output", a->output, "folder for report.json, microscope.png, supervisor.png");
  r->add_option("--realtime", a->realtime, "on (try SCHED_FIFO + mlockall, warn if refused), off, enforce");
  r->add_option("--size", a->size, "microscope view WxH (default: the scenario's)");
  r->add_option("--haptic-cpu", a->haptic_cpu, kHapticCpuHelp);
  r->add_option("--spin-us", a->spin_us, "spin the last N µs before each haptic deadline (default 500)");
  r->add_flag("--json", a->json, "print the final report as JSON");
  r->add_flag("--quiet", a->quiet, "no progress line");
  r->add_flag("--full-frames", a->full_frames, "redraw the whole microscope view every frame (default: only what changed)");
  r->add_option("--audio", a->audio, "the instruments' sound: on, off, or auto (default: on in a window, off headless)");
  r->add_option("--audio-out", a->audio_out, "also write the sound to FILE.wav (48 kHz, 16-bit mono), headless too");
  addTextureBudgetOption(r, a->texture_budget_mb);
  a->results.add(r);
  a->windows.add(r);
  r->callback([&run, a] {
    run = [a] {
      ResultsDb db = openResults(a->results);
      const std::string started = utcNow();
      SimOptions o;
      o.scenario = a->scenario.empty() ? shippedConfig("scenarios/craniotomy.json") : a->scenario;
      a->dev.apply(o);
      o.probe_script = a->probe_script;
      o.headless = a->headless;
      a->windows.apply(o);
      o.incremental = !a->full_frames;
      o.texture_budget_mb = a->texture_budget_mb;
      o.seconds = a->seconds;
      o.audio = a->audio;
      o.audio_out = a->audio_out;
      o.trainee = a->results.trainee;
      if (a->take_over.empty() != (a->at < 0.0))
        throw InputError("--take-over", "give a recording and the time to go on from, both: --take-over FILE --at T");
      o.take_over_from = a->take_over;
      o.take_over_at_s = a->at;
      o.realtime = realtimeFrom(a->realtime);
      o.haptic_cpu = a->haptic_cpu;
      o.spin_ns = spinNs(a->spin_us);
      if (!a->size.empty()) {
        const glm::ivec2 size = parseSize(a->size, "--size");
        o.render_width = size.x;
        o.render_height = size.y;
      }
      Progress progress("run", o.seconds, "s", progressMode(a->quiet, a->json));
      o.on_progress = [&progress](const LiveFigures& f) {
        progress.setTotal(f.total_seconds);
        progress.update(f.seconds, liveFigures(f.edits, f.tumour_removed_fraction, f.period_error_p99_us));
      };
      o.output_dir = a->output;
      const StoredRun session = runAndStore(o, progress, db, a->results, started);
      const SimResult& res = session.res;
      nlohmann::json j = report(res);
      j["results"] = session.resultsJson(db);
      if (!a->output.empty()) {
        std::filesystem::create_directories(a->output);
        writePng(a->output + "/microscope.png", res.microscope);
        writePng(a->output + "/supervisor.png", res.supervisor);
        std::ofstream(a->output + "/report.json") << j.dump(2) << "\n";
      }
      if (a->json) {
        std::printf("%s\n", j.dump().c_str());
      } else {
        if (!res.realtime_warning.empty()) std::printf("warning: %s\n", res.realtime_warning.c_str());
        if (res.sound && !res.sound_report.warning.empty()) std::printf("warning: audio: %s\n", res.sound_report.warning.c_str());
        if (res.sound && !res.sound_report.wav_path.empty())
          std::printf("sound: %.1f s written to %s\n", double(res.sound_report.wav_samples) / SoundThread::kSampleRate,
                      res.sound_report.wav_path.c_str());
        std::printf("scenario %s on %s, probe: %s, %.1f s\n", res.scenario.name.c_str(), res.scenario.volume.c_str(),
                    res.probe_name.c_str(), res.seconds);
        std::printf("haptics: %llu ticks, period error p99 %.0f us, work p99 %.0f us, %llu heap allocations after start\n",
                    (unsigned long long)res.haptic.ticks, res.haptic.period_error_us.quantile(0.99),
                    res.haptic.work_us.quantile(0.99), (unsigned long long)res.haptic.allocations_after_start);
        std::printf("edits: %llu sent, %llu applied, %llu lost; %llu frames, cut-to-photon p99 %.1f ms\n",
                    (unsigned long long)res.edits_sent, (unsigned long long)res.edits_applied,
                    (unsigned long long)res.edits_lost, (unsigned long long)res.render.frames,
                    percentile(res.render.cut_to_photon_ms, 0.99));
        if (res.haptic.pool_full) std::printf("warning: cutting stopped: the LLO's spare brick/node pools are used up\n");
        for (int s = 2; s < int(kIoStatusCount); ++s)
          if (res.haptic.fault_episodes[size_t(s)])
            std::printf("device fault: %s, %llu times (probe put in its safe state each time)\n", ioStatusName(IoStatus(s)),
                        (unsigned long long)res.haptic.fault_episodes[size_t(s)]);
        std::printf(
            "score: %.1f  (tumour removed %.1f%% = %.0f mm3, healthy tissue removed %.0f mm3; the approach took %.0f mm3 "
            "of skin, bone and CSF)\n",
            res.score.score, 100.0 * res.score.tumour_removed_fraction, res.score.tumour_removed_mm3,
            res.score.healthy_removed_mm3, res.score.approach_removed_mm3);
        std::printf("metrics: %s\n", metricsLine(res.metrics).c_str());
        if (res.field) std::printf("bleeding: %s\n", fieldLine(res.field_metrics).c_str());
        if (res.paged)
          std::printf("texture: the scan is over the %.0f MB texture budget; the paged brick atlas sent %zu bricks and "
                      "evicted %zu\n",
                      double(res.texture_budget) / 1048576.0, res.bricks_paged_in, res.bricks_evicted);
        for (const std::string& f : res.blackbox_files) std::printf("black-box dump: %s\n", f.c_str());
        std::printf("results: session %lld of trainee %s in %s\n", (long long)session.stored.id,
                    session.stored.trainee.c_str(), db.target().c_str());
        if (!a->output.empty()) std::printf("pictures and report in %s/\n", a->output.c_str());
      }
      const int rec_rc = recordingStatus(res, !a->json);
      return res.edits_lost == 0 ? rec_rc : kExitFailure;
    };
  });

  struct TimingArgs {
    double seconds = 10.0, spin_us = kDefaultSpinUs;
    bool full_frames = false, quiet = false, window = false;
    double texture_budget_mb = 0.0;
    WindowArgs windows;
    DeviceArgs dev;
    std::string json, plot, scenario, realtime = "on", size = "256x256", haptic_cpu = "auto";
    ResultsArgs results;
  };
  auto t = std::make_shared<TimingArgs>();
  CLI::App* c = app.add_subcommand("timing", "timing test with the simulated probe: a bare-loop baseline, then the full system");
  c->add_option("--seconds", t->seconds, "seconds for the baseline and again for the system (default 10)");
  c->add_option("--json", t->json, "write the results as JSON to FILE");
  c->add_option("--plot", t->plot, "write an SVG histogram of period error, system against baseline");
  c->add_option("--scenario", t->scenario, "scenario JSON (default config/scenarios/craniotomy.json)");
  c->add_option("--realtime", t->realtime, "on, off or enforce (default on)");
  c->add_option("--size", t->size, "microscope view WxH (default 256x256)");
  c->add_option("--haptic-cpu", t->haptic_cpu, kHapticCpuHelp);
  t->dev.add(c, "sim (default), hid, usb, falcon, falcon-emulator or replay:FILE: whose per-tick I/O time to measure",
             "record every haptic tick of the system run to FILE (HDF5)");
  c->add_option("--spin-us", t->spin_us, "spin the last N µs before each haptic deadline instead of sleeping (default 500)");
  c->add_flag("--full-frames", t->full_frames, "redraw the whole microscope view every frame (the baseline for cut-to-photon)");
  addTextureBudgetOption(c, t->texture_budget_mb);
  c->add_flag("--quiet", t->quiet, "no progress lines");
  c->add_flag("--window", t->window,
              "run the system in its real windows (needs an X server; xvfb-run in CI): cut-to-photon includes the swap");
  t->windows.add(c);
  t->results.add(c);
  c->callback([&run, t] {
    run = [t] {
      if (!(t->seconds > 0.0)) throw InputError("--seconds", "must be positive");
      ResultsDb db = openResults(t->results);
      const std::string started = utcNow();
      RealtimeSettings rts = realtimeFrom(t->realtime);
      requireRealtime(rts);  // before the baseline's thread starts
      // The baseline runs where the system's haptic thread will.
      RealtimeSettings base_rts = rts;
      base_rts.cpu = planCpus(t->haptic_cpu, allowedCpus()).haptic_cpu;
      const Progress::Mode mode = progressMode(t->quiet, false);
      BareLoopInfo base_info;
      const int64_t spin_ns = spinNs(t->spin_us);
      Progress base_progress("timing, baseline (bare 1 kHz loop)", t->seconds, "s", mode);
      const Histogram base = runBareLoop(t->seconds, 1000000, spin_ns, base_rts, &base_info, [&](double s) {
        base_progress.update(s);
      });
      char base_line[96];
      std::snprintf(base_line, sizeof base_line, "period error p99 %.0f us, p99.9 %.0f us", base.quantile(0.99), base.quantile(0.999));
      base_progress.finish(t->seconds, base_line);
      Progress progress("timing, system (haptics + scripted cutting + rendering)", t->seconds, "s", mode);
      SimOptions o;
      o.scenario = t->scenario.empty() ? shippedConfig("scenarios/craniotomy.json") : t->scenario;
      o.headless = !t->window;
      o.phase_timing = true;
      o.texture_budget_mb = t->texture_budget_mb;
      t->windows.apply(o);
      o.seconds = t->seconds;
      o.loop_script = true;
      o.realtime = rts;
      o.haptic_cpu = t->haptic_cpu;
      o.spin_ns = spin_ns;
      t->dev.apply(o);
      o.trainee = t->results.trainee;
      o.incremental = !t->full_frames;
      const glm::ivec2 size = parseSize(t->size, "--size");
      o.render_width = size.x;  // headless; a window's eyes take --eye-size
      o.render_height = size.y;
      o.on_progress = [&progress](const LiveFigures& f) {
        progress.update(f.seconds, liveFigures(f.edits, f.tumour_removed_fraction, f.period_error_p99_us));
      };
      const StoredRun session = runAndStore(o, progress, db, t->results, started);
      const SimResult& res = session.res;
      nlohmann::json j = report(res);
      j["results"] = session.resultsJson(db);
      j["baseline_period_error_us"] = quantiles(base);
      j["baseline_late_ticks_over_1ms"] = base.countAbove(1000.0);
      j["baseline_thread"] = usage(base_info.usage);
      j["baseline_late_ticks"] = lateTicks(base_info.late);
      j["spin_us"] = t->spin_us;
      const auto phase = [](const std::vector<double>& v) { return nlohmann::json{{"p50", percentile(v, 0.5)}, {"p99", percentile(v, 0.99)}}; };
      j["frame_phases_ms"] = {{"edits", phase(res.render.phase_edits_ms)},
                              {"eyes", phase(res.render.phase_eyes_ms)},
                              {"supervisor", phase(res.render.phase_supervisor_ms)},
                              {"present", phase(res.render.phase_present_ms)}};
      j["p999_over_baseline"] = base.quantile(0.999) > 0 ? res.haptic.period_error_us.quantile(0.999) / base.quantile(0.999) : 0.0;
      if (!t->json.empty()) std::ofstream(t->json) << j.dump(2) << "\n";
      if (!t->plot.empty())
        writePeriodErrorSvg(t->plot, res.haptic.period_error_us, base, "microsim timing: 1 kHz haptic period error");
      std::printf("%s\n", j.dump(2).c_str());
      std::fprintf(stderr, "%s", periodErrorSummary(res.haptic.period_error_us, base).c_str());
      const int rec_rc = recordingStatus(res, false);
      return res.edits_lost == 0 ? rec_rc : kExitFailure;
    };
  });
}

}  // namespace microsim::cli
