#include "rt/sim/session.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "rt/sim/config_dir.h"
#include "rt/sim/session_devices.h"
#include "rt/sim/session_meta.h"
#include "scene/error.h"
#include "scene/llo_checksum.h"
#include "scene/proximity.h"

namespace microsim {
namespace {

// The tick ring between the haptic thread and the recorder: 5 s of ticks (~1 MiB).
// A longer disk stall drops ticks from the recording (counted), never a cut.
constexpr size_t kRecordRingTicks = 5000;

// llvmpipe sizes its rasteriser pool from the machine's CPU count; with the haptic
// CPU taken, ask for as many as are left (unless the user chose a number).
void useRenderCpus(const CpuPlan& cpus) {
  if (cpus.others.empty()) return;
  setenv("LP_NUM_THREADS", std::to_string(cpus.others.size()).c_str(), /*overwrite=*/0);
}

std::vector<std::string> toolNames(const Scenario& sc) {
  std::vector<std::string> n;
  for (const ToolSpec& t : sc.tools) n.push_back(t.name);
  return n;
}

}  // namespace

SimSession::SimSession(const SimOptions& opts) : o_(opts) {
  if (o_.control) control_ = o_.control;
  if (o_.controls) queue_ = o_.controls;
}

SimSession::~SimSession() {
  // Whatever threw, the threads stop before the rings, metrics and snapshots they write
  // to go out of scope.
  if (haptic_) haptic_->stop();
  if (field_) field_->stop();
}

double SimSession::sessionSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void SimSession::build() {
  requireRealtime(o_.realtime);  // before any thread (device or haptic) starts
  // Before any thread starts, so that the device threads and Mesa's workers inherit
  // the confinement and the haptic thread's CPU is left to it.
  res_.cpus = planCpus(o_.haptic_cpu, allowedCpus());
  confine_.emplace(res_.cpus);
  useRenderCpus(res_.cpus);
  loadScene();
  openDevices();
  makeHaptic();
  makeRecording();
  makeField();
  makeRender();
  makeSound();
}

// The scenario, its tissues and its scan, or what a recording had reached at the time
// the session takes over from it.
void SimSession::loadScene() {
  if (!o_.take_over_from.empty()) branch_ = branchPoint(o_.take_over_from, o_.take_over_at_s);
  res_.scenario = branch_ ? branch_->scenario : loadScenario(o_.scenario);
  tissues_ = branch_ ? branch_->tissues : sc().tissues.empty() ? TissueTable() : TissueTable::load(sc().tissues);
  tf_path_ = sc().microscope_tf.empty() ? sc().tf : sc().microscope_tf;
  // One encode, two copies with the same spare pools: both replay the same edits.
  haptic_llo_.emplace(branch_ ? std::move(branch_->llo) : loadScenarioLlo(sc()));
  render_llo_.emplace(*haptic_llo_);
  initial_ = branch_ ? branch_->initial : countLabels(*haptic_llo_);
  const int e = haptic_llo_->treeEdge();
  res_.full_volume_bytes = size_t(e) * size_t(e) * size_t(e) * (haptic_llo_->meta().has_labels ? 2 : 1);
  const glm::dvec3 sp = haptic_llo_->meta().spacing_mm;
  voxel_mm3_ = sp.x * sp.y * sp.z;
}

void SimSession::openDevices() {
  const glm::dvec3 extent = glm::dvec3(haptic_llo_->meta().dims) * haptic_llo_->meta().spacing_mm;
  probe_ = makeSessionProbe(o_, sc(), extent, mouse_);
  sim_ = dynamic_cast<SimProbe*>(probe_.get());  // before the panel wraps it
  replay_ = dynamic_cast<ReplayProbe*>(probe_.get());
  if (sc().gpio.any()) probe_ = withGpioPanel(std::move(probe_), sc().gpio, o_.test.open_gpio_line);
  if (sc().gpio.anyPedal()) pedals_ = microscopePedals(sc().gpio, o_.test.open_gpio_line);
  // The backend's device thread feeds the haptic thread: one step below it.
  if (o_.realtime.enable) probe_->setDeviceThreadPriority(std::max(1, o_.realtime.priority - 1));
  probe_->open();
  res_.probe_name = probe_->capabilities().name;
  res_.force_from_contact_model = !probe_->capabilities().has_force();
  if (!sim_ && !replay_ && o_.seconds <= 0.0 && o_.headless)
    throw InputError("--seconds", "a headless run with a real device needs a duration");
}

void SimSession::makeHaptic() {
  hc_.realtime = o_.realtime;
  hc_.realtime.cpu = res_.cpus.haptic_cpu;
  hc_.spin_ns = o_.spin_ns;
  toolsInto(hc_, sc(), haptic_llo_->meta());
  if (branch_) {
    hc_.has_start_tool = true;  // the tool goes on from where it was at the branch
    hc_.start_tool_mm = branch_->tool_scene_mm;
  }
  hc_.blackbox_ticks = size_t(sc().blackbox_seconds * 1e9 / double(hc_.period_ns) + 0.5);
  hc_.field_step_ticks = sc().bleeding.enabled ? sc().bleeding.step_ticks : 0;
  haptic_ = std::make_unique<HapticLoop>(*probe_, *haptic_llo_, tissues_, buffer_, hc_);
  dumper_ = std::make_unique<BlackBoxDumper>(haptic_->blackbox(), o_.output_dir, o_.on_note);
  dumper_->listenForSignal();
  metrics_ = std::make_unique<MetricsAccumulator>(tissues_, initial_, voxel_mm3_, sc().scoring);
  sinks_.metrics = metrics_.get();
  // A reset goes back to the scan as the session began, on both copies.
  reset_llo_.emplace(*haptic_llo_);
  if (!haptic_llo_->sameShape(*reset_llo_)) throw InputError(sc().file, "the scan's LLO cannot be reset in place");
  sinks_.reset_from = &*reset_llo_;
  res_.initial_llo_checksum = lloChecksum(*reset_llo_);
  sinks_.live = &live_ring_;
}

// The recording: its file and metadata now (a bad path stops the run before it starts),
// the recorder thread from just before the haptic thread.
void SimSession::makeRecording() {
  if (o_.record_path.empty()) return;
  SessionMeta meta = sessionMeta(o_, sc(), tf_path_, *probe_, *haptic_llo_, res_.initial_llo_checksum,
                                 branch_ ? &*branch_ : nullptr);
  meta.period_ns = hc_.period_ns;
  meta.start_monotonic_ns = monotonicNs();
  writer_ = std::make_unique<SessionWriter>(o_.record_path, meta);
  record_ring_ = std::make_unique<SessionTickRing>(kRecordRingTicks);
  sinks_.record = record_ring_.get();
  sinks_.session_start_ns = meta.start_monotonic_ns;
  recorder_ = std::make_unique<Recorder>(
      *record_ring_, *writer_,
      RecorderConfig{.tissues = &tissues_, .stall_until_ns = o_.test.record_stall_until_ns, .tool_names = toolNames(sc())});
}

// The operating field: its thread follows the same edits on its own copy.
void SimSession::makeField() {
  if (!sc().bleeding.enabled) return;
  field_ = std::make_unique<FieldLoop>(buffer_, *reset_llo_, tissues_, fieldConfigFor(sc(), hc_.period_ns), sc().spare_bricks);
}

void SimSession::makeRender() {
  rc_ = sceneRenderConfig(sc(), render_llo_->meta(), o_.headless, o_.lighting, o_.render_width, o_.render_height);
  rc_.mouse = o_.device == "mouse" ? &mouse_ : nullptr;
  rc_.stall_until_ns = o_.test.render_stall_until_ns;
  rc_.incremental = o_.incremental;
  if (o_.texture_budget_mb > 0) rc_.texture_budget = size_t(o_.texture_budget_mb * 1048576.0);
  rc_.display = withOverrides(sc().display, o_.display);
  rc_.convergence_mm = sc().convergence_mm;
  rc_.phase_timing = o_.phase_timing;
  res_.frame_rate_hz = o_.frame_rate_hz > 0.0 ? o_.frame_rate_hz : sc().frame_rate_hz;
  rc_.hz = res_.frame_rate_hz;
  rc_.governor = o_.governor;
  rc_.governor.budget_ms = 1000.0 / res_.frame_rate_hz;
  rc_.reset_llo = &*reset_llo_;
  rc_.controls = queue_;
  rc_.field = field_ ? &field_->picture() : nullptr;
  // The labels the scan holds, for the console's hide and show.
  uc_.tissues = &tissues_;
  for (int l = 1; l < 256; ++l)
    if (initial_[size_t(l)] > 0) uc_.labels.push_back(uint8_t(l));
  uc_.warn_distance_mm = o_.warn_distance_mm >= 0.0 ? o_.warn_distance_mm : sc().warn_distance_mm;
  uc_.trainee = o_.trainee;
  uc_.scenario = sc().name;
  uc_.tool_names = toolNames(sc());
  ui_ = std::make_unique<SessionUi>(uc_, *queue_);
  if (!o_.headless) rc_.content = ui_.get();
  for (uint8_t l : uc_.labels)
    if (tissues_[l].critical) critical_mask_ |= labelBit(l);
  render_ = std::make_unique<RenderLoop>(*render_llo_, tissues_, buffer_, rc_);
  live_.total_seconds = o_.seconds > 0.0                        ? o_.seconds
                        : sim_ && !o_.loop_script && o_.headless ? sim_->script().duration_s()
                        : replay_ && !o_.loop_script             ? replay_->durationSeconds()
                                                                 : 0.0;
  shot_dir_ = o_.screenshot_dir.empty() ? (o_.output_dir.empty() ? "." : o_.output_dir) : o_.screenshot_dir;
  snaps_.reserve(256);
  health_.recording = recorder_ != nullptr;
}

// The instruments' sound: on by default in a window, off headless; the WAV is opened
// here, so that a path that cannot be written stops the run before it starts.
void SimSession::makeSound() {
  if (o_.audio != "auto" && o_.audio != "on" && o_.audio != "off")
    throw InputError("--audio", "'" + o_.audio + "' is not on, off or auto");
  const bool audio_live = o_.audio == "on" || (o_.audio == "auto" && !o_.headless);
  if (!audio_live && o_.audio_out.empty()) return;
  SoundSettings ss;
  ss.synth = sc().audio;
  ss.live = audio_live;
  ss.wav_path = o_.audio_out;
  ss.warn_distance_mm = uc_.warn_distance_mm;
  ss.alsoft_conf = configPath("alsoft.conf");
  sound_ = std::make_unique<SoundThread>(ss, sound_params_, vessel_mm_);
}

void SimSession::start() {
  // The windows (or the headless context) first: a display that cannot give them stops
  // the run before any thread starts.
  render_->open();
  if (recorder_) recorder_->start();
  if (sound_) {
    sinks_.sound = &sound_params_;  // its clock from the haptic thread's start
    if (field_) sinks_.sound_fluid = &field_->suctionInFluid();
    sound_->start();
    if (!sound_->report().warning.empty() && o_.on_note) o_.on_note("audio: " + sound_->report().warning);
  }
  if (field_) field_->start();
  haptic_->start(sinks_);
  // --seconds counts from here: opening the windows and making the textures (seconds
  // for a large scan under a sanitizer) is not session time.
  t0_ = std::chrono::steady_clock::now();
  started_ = true;
  res_.realtime_warning = haptic_->stats().realtime.warning;  // written before running_ was set
}

void SimSession::apply(const ControlCommand& c, double s) {
  const auto note = [&](const std::string& kind, const std::string& detail) {
    if (recorder_) recorder_->noteEvent(int64_t(s * 1e9), haptic_->ticksLive(), kind, detail);
  };
  const auto label = [&](uint8_t l) { return std::to_string(l) + " " + tissues_[l].name; };
  switch (c.what) {
    case Command::kTogglePause: control_->paused.store(!control_->paused.load()); break;
    case Command::kReset: (void)haptic_->requestReset(); break;
    case Command::kToggleLabel: {
      if (c.label <= 0 || c.label > 255) break;
      const uint8_t l = uint8_t(c.label);
      const bool show = !render_->labelVisible(l);
      render_->setLabelVisible(l, show);
      note(show ? "show" : "hide", label(l));
      break;
    }
    case Command::kShowAll:
      for (int l = 1; l < 256; ++l)
        if (!render_->labelVisible(uint8_t(l))) {
          render_->setLabelVisible(uint8_t(l), true);
          note("show", label(uint8_t(l)));
        }
      break;
    case Command::kNextTool:
      tool_in_hand_ = uint8_t((tool_in_hand_ + 1) % std::max<size_t>(1, sc().tools.size()));
      haptic_->setTool(tool_in_hand_);
      break;
    case Command::kToggleFullscreen: render_->toggleFullscreen(c.label); break;
    case Command::kToggleHelp: ui_->toggleHelp(); break;
    case Command::kToggleHud: ui_->toggleHud(); break;
    case Command::kScreenshot: {
      char b[32];
      std::snprintf(b, sizeof b, "/shot-%03d-", ++shots_);
      render_->requestScreenshot(shot_dir_ + b);
      break;
    }
    case Command::kBlackBoxDump: haptic_->blackbox().requestDump(); break;
    case Command::kToggleIrrigation:
      haptic_->setIrrigating(!haptic_->irrigating());
      note(haptic_->irrigating() ? "irrigate" : "irrigate off", "");
      break;
    default: render_->applyView(c); break;
  }
}

bool SimSession::onFrame() {
  const double s = sessionSeconds();
  (void)dumper_->poll();
  fv_.frame++;
  fv_.seconds = s;
  fv_.edits_sent = buffer_.editsSent();
  fv_.edits_applied = render_->stats().edits_applied;
  fv_.resets = haptic_->resetsDone();
  fv_.paused = control_->paused.load();
  if (o_.on_frame) o_.on_frame(fv_, *queue_);
  takeInputs(s);
  followScript();
  haptic_->setPaused(control_->paused.load(std::memory_order_relaxed));
  snaps_.clear();
  LiveSnapshot snap;
  while (live_ring_.tryPop(snap)) snaps_.push_back(snap);
  if (!snaps_.empty()) last_snap_ = snaps_.back();
  const double near_mm = vesselDistanceMm();
  if (!o_.headless) updateConsole(s, near_mm);
  reportProgress(s);
  if (o_.picture_at_s >= 0.0 && res_.picture_at.width == 0 && s >= o_.picture_at_s) {
    res_.picture_at = render_->snapshot(render_->microscope());  // as of the last frame's edits and field
  }
  if (o_.seconds > 0.0) return s < o_.seconds;
  if (sim_) return !sim_->finished(monotonicNs());
  if (replay_) return !replay_->finished();
  return true;
}

// The pedals' steps and every queued command, in order.
void SimSession::takeInputs(double s) {
  if (pedals_) {
    const uint8_t p = pedals_->poll();
    if (p & MicroscopePedals::kZoomIn) queue_->push({Command::kZoom, 0, 1.0 / kZoomStep});
    if (p & MicroscopePedals::kZoomOut) queue_->push({Command::kZoom, 0, kZoomStep});
    if (p & MicroscopePedals::kFocusIn) queue_->push({Command::kFocus, 0, kFocusStepMm});
    if (p & MicroscopePedals::kFocusOut) queue_->push({Command::kFocus, 0, -kFocusStepMm});
  }
  for (const ControlCommand& c : queue_->take()) apply(c, s);
}

// The script changes instruments where the surgeon would (the drill for the bone, the
// aspirator for the tumour), as the T key does.
void SimSession::followScript() {
  if (!sim_) return;
  const int want = sim_->scriptedTool(monotonicNs());
  if (want >= 0 && size_t(want) < sc().tools.size() && want != tool_in_hand_) {
    tool_in_hand_ = uint8_t(want);
    haptic_->setTool(tool_in_hand_);
  }
}

// The vessel's distance, for the HUD's warning and the proximity tone; < 0 when none
// is near, or neither asks.
double SimSession::vesselDistanceMm() {
  if (o_.headless && !sound_) return -1.0;
  const glm::dvec3 tip(last_snap_.tool_scene_mm[0], last_snap_.tool_scene_mm[1], last_snap_.tool_scene_mm[2]);
  const double near_mm = distanceToLabels(*render_llo_, tip, critical_mask_, 2.0 * uc_.warn_distance_mm + 1.0);
  if (sound_) vessel_mm_.publish(near_mm);
  return near_mm;
}

void SimSession::updateConsole(double s, double near_mm) {
  if (s - last_health_s_ >= 1.0) {
    health_.fps = last_health_s_ < 0.0 ? 0.0 : double(render_->stats().frames - frames_at_health_) / (s - last_health_s_);
    frames_at_health_ = render_->stats().frames;
    last_health_s_ = s;
    health_.period_error_p99_us = haptic_->periodErrorQuantileLive(0.99);
  }
  // Lost where it can happen: the haptic side's pools, and the render side's gaps in the
  // stream (a record the buffer refused among them) and records its copy could not hold.
  health_.edits_lost = render_->stats().edits_lost + haptic_->editsLostLive();
  health_.recording_dropped = haptic_->recordDropped();
  health_.render_scale = render_->stats().render_scale;
  health_.field = field_ != nullptr;
  if (field_) (void)field_->metricsLive(health_.field_metrics);
  ui_->update(snaps_, near_mm, health_, render_->transferFunction(), render_->microscope().projection);
}

void SimSession::reportProgress(double s) {
  if (!o_.on_progress || s - last_report_s_ < 0.1) return;
  last_report_s_ = s;
  live_.seconds = s;
  live_.edits = buffer_.editsSent();
  live_.tumour_removed_fraction = computeScore(render_->stats().removed, initial_, tissues_, voxel_mm3_).tumour_removed_fraction;
  live_.period_error_p99_us = haptic_->periodErrorQuantileLive(0.99);
  o_.on_progress(live_);
}

SimResult SimSession::harvest() {
  stopThreads();
  res_.llo_checksum = lloChecksum(*haptic_llo_);
  res_.resets = haptic_->resetsDone();
  (void)dumper_->poll();  // a fault in the last frame
  res_.blackbox_files = dumper_->files();
  render_->drain();
  res_.seconds = started_ ? sessionSeconds() : 0.0;
  res_.haptic = haptic_->stats();
  res_.render = render_->stats();
  harvestScore();
  harvestRecording();
  harvestViews();
  return std::move(res_);
}

void SimSession::stopThreads() {
  haptic_->stop();
  if (field_) {
    field_->stop();  // applies what the haptic thread left in the ring: the field ends where the session did
    const OperatingField& f = field_->field();
    res_.field = true;
    res_.field_metrics = f.metrics();
    res_.field_sources = f.sources();
    res_.field_history = f.history();
    res_.field_checksum = f.checksum();
    res_.field_records = field_->records();
    res_.field_lost = buffer_.fieldLost();
    res_.field_step_p50_us = field_->stepUs().quantile(0.5);
    res_.field_step_p99_us = field_->stepUs().quantile(0.99);
  }
  if (sound_) {
    sound_->stop();
    res_.sound = true;
    res_.sound_report = sound_->report();
  }
}

void SimSession::harvestScore() {
  res_.edits_sent = buffer_.editsSent();
  res_.edits_applied = res_.render.edits_applied;
  // Pools full on either side, records never delivered (a gap in the sequence, which
  // also covers one the buffer refused), and any still undelivered after the drain.
  res_.edits_lost = res_.render.edits_lost + res_.haptic.edits_pool_full +
                    (res_.edits_sent > res_.edits_applied ? res_.edits_sent - res_.edits_applied : 0);
  res_.score = computeScore(res_.render.removed, initial_, tissues_, voxel_mm3_);
  res_.metrics = metrics_->total();
  if (res_.field) addBloodLoss(res_.metrics, res_.field_metrics.blood_loss_ml, sc().scoring);
  res_.metric_windows = metrics_->windows();
  res_.voxel_mm3 = voxel_mm3_;
  res_.score.score = res_.metrics.composite;
  for (int l = 0; l < kMetricLabels; ++l) res_.tissue_names.push_back(tissues_[uint8_t(l)].name);
}

void SimSession::harvestRecording() {
  if (!recorder_) return;
  recorder_->stop();  // drains what the haptic thread left in the ring
  const RecorderStats& rs = recorder_->stats();
  RecordingInfo info;
  info.path = o_.record_path;
  info.ticks_written = rs.ticks_written;
  info.dropped_ticks = haptic_->recordDropped();
  info.events = rs.events_written;
  info.recorder_cpu_seconds = rs.cpu_seconds;
  info.max_write_ms = rs.max_write_ms;
  info.error = rs.error;
  SessionSummary sum;
  sum.ticks = res_.haptic.ticks;
  sum.recorded_ticks = rs.ticks_written;
  sum.dropped_ticks = info.dropped_ticks;
  sum.final_llo_checksum = res_.llo_checksum;
  sum.seconds = res_.seconds;
  sum.score = res_.score.score;
  sum.tumour_removed_fraction = res_.score.tumour_removed_fraction;
  sum.healthy_removed_mm3 = res_.score.healthy_removed_mm3;
  sum.approach_removed_mm3 = res_.score.approach_removed_mm3;
  sum.edits_sent = res_.edits_sent;
  sum.ended_utc = utcNowIso();
  sum.final_field_checksum = res_.field_checksum;
  sum.blood_loss_ml = res_.field_metrics.blood_loss_ml;
  if (info.error.empty()) {
    writer_->close(sum);
    info.checksum = fileChecksum(o_.record_path);
    std::error_code ec;
    info.file_bytes = std::filesystem::file_size(o_.record_path, ec);
  }
  res_.recording = info;
}

// The windows' shots, places and the views as the session left them.
void SimSession::harvestViews() {
  RenderLoop& r = *render_;
  if (!o_.headless && !o_.screenshot_dir.empty()) {
    std::filesystem::create_directories(o_.screenshot_dir);
    r.screenshotNow(o_.screenshot_dir + "/");
  }
  res_.screenshots = r.screenshotFiles();
  if (Screens* win = r.screens()) {
    res_.window_sizes = win->windowSizes();
    res_.window_positions = win->windowPositions();
    res_.window_titles = win->titles();
  }
  res_.render_llo_checksum = lloChecksum(*render_llo_);
  res_.microscope_live = r.finishFrame();
  res_.microscope_camera = r.microscope();
  res_.microscope = r.snapshot(r.microscope());  // the view as the trainee left it (zoomed, moved)
  res_.supervisor = r.snapshot(rc_.supervisor);
  res_.texture_bytes = r.textureBytes();
  res_.texture_budget = r.textureBudget();
  res_.paged = r.paged();
  res_.bricks_paged_in = r.bricksPagedIn();
  res_.bricks_evicted = r.bricksEvicted();
  res_.proxies = r.proxiesName();
  res_.classification = r.classificationName();
  res_.lod_levels = r.lodLevels();
  res_.detail_level = r.detailLevel();
  res_.eyes_max_level = r.stats().eyes_max_level;
  res_.supervisor_max_level = r.stats().supervisor_max_level;
}

}  // namespace microsim
