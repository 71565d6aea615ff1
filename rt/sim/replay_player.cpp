#include "rt/sim/replay_player.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "rt/audio/sound_thread.h"
#include "rt/sim/render_loop.h"
#include "rt/sim/replay_state.h"
#include "rt/sim/simulator.h"
#include "rt/sim/view_setup.h"
#include "scene/error.h"
#include "scene/llo_checksum.h"
#include "scene/proximity.h"

namespace microsim {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kMinSpeed = 0.25, kMaxSpeed = 8.0, kStepSeconds = 5.0;
constexpr auto kIdle = std::chrono::milliseconds(2);

// What the replay thread and the main thread hand each other for a backward seek: the
// replay thread asks, the main thread (between frames) puts the view back to the start
// and answers; then the replay thread runs the ticks again from the first.
enum ResetState : int { kNoReset = 0, kResetAsked = 1, kResetDone = 2 };

bool flagged(const SessionEvent& e) {
  const std::string k = e.kind;
  return k == "over-limit" || k == "critical-contact" || k == "fault";
}

// Edge-triggered keys: true once per press.
struct Keys {
  bool was[7] = {};
  bool pressed(const RenderLoop& r, LoopKey k) {
    const bool down = r.keyDown(k);
    bool& w = was[int(k)];
    const bool p = down && !w;
    w = down;
    return p;
  }
};

// One replay: the recording, the view's copy and the replay thread's haptic loop.
// Main thread, but for replayThread() and what it calls (the replay thread).
class Player {
 public:
  Player(const std::string& path, const ReplayPlayerOptions& opts);
  ReplayPlayerResult run();

 private:
  void makeSound();
  void begin();
  // The replay thread.
  void replayThread();
  bool takeSeek();
  bool waitForDue(double s);
  void stepTick(const SessionTick& t);
  // The main thread, once a frame.
  bool onFrame();
  void takeKeys();
  std::string title() const;
  void harvest();

  const ReplayPlayerOptions& opts_;
  const SessionRecording rec_;
  ReplayStart st_;
  const Llo pristine_;  // what a backward seek starts again from
  Llo render_llo_;
  ReplayControl own_ctl_;
  ReplayControl& ctl_;
  const double total_s_;
  SceneBuffer buffer_;
  const bool bleeding_;
  LatestPicture<FieldVoxel> field_picture_;
  std::unique_ptr<RenderLoop> render_;

  // The replay thread's state; read by the main thread only after join.
  RecordedDevice device_;
  const HapticConfig hc_;
  std::unique_ptr<Llo> work_;
  std::unique_ptr<HapticLoop> loop_;
  std::unique_ptr<MetricsAccumulator> metrics_;
  std::unique_ptr<OperatingField> field_;
  uint64_t pictures_ = 0;  // published: the count, so that a new field's pictures are always newer
  uint64_t differing_ = 0;
  int64_t first_difference_ = -1;
  // Where the replay thread is and how it is paced.
  struct Pace {
    size_t i = 0;             // the next tick
    double target_s = -1.0;   // running at full speed up to here
    double anchor_s = 0.0, speed = 1.0;
    Clock::time_point anchor_wall;
    bool was_paused = false;
    void reanchor(double s) {
      anchor_s = s;
      anchor_wall = Clock::now();
    }
  } pace_;
  // The session's sound, as the replayed steps make it (the window only); silent while
  // paused and at the end.
  LatestValue<SoundParams> sound_params_;
  LatestValue<double> vessel_mm_;  // the tip's distance to the vessel, from the replay thread: the proximity tone
  uint32_t critical_mask_ = 0;
  std::unique_ptr<SoundThread> sound_;

  ReplayPlayerResult out_;
  std::atomic<int> reset_{kNoReset};
  std::atomic<bool> stop_{false};
  Keys keys_;
  int frames_after_end_ = 0;
};

Player::Player(const std::string& path, const ReplayPlayerOptions& opts)
    : opts_(opts),
      rec_(readSession(path)),
      st_(replayStartOf(rec_, path)),
      pristine_(st_.llo),
      render_llo_(st_.llo),
      ctl_(opts.control ? *opts.control : own_ctl_),
      total_s_(rec_.ticks.empty() ? 0.0 : double(rec_.ticks.back().time_ns) * 1e-9),
      bleeding_(st_.scenario.bleeding.enabled),
      device_(rec_.meta),
      hc_(replayConfigFor(rec_.meta, st_)) {
  ctl_.speed.store(opts.speed);
  ctl_.finished.store(false);
  if (opts.from_s > 0.0) ctl_.seek_s.store(opts.from_s);
  RenderLoopConfig rc = sceneRenderConfig(st_.scenario, render_llo_.meta(), opts.headless, Lighting{.on = true});
  rc.reset_llo = &pristine_;  // a recorded reset puts the view back here
  // The operating field, stepped on the replay thread from the same records: the blood
  // as the session had it, in the view.
  if (bleeding_) {
    buffer_.enableField();
    rc.field = &field_picture_;
  }
  render_ = std::make_unique<RenderLoop>(render_llo_, st_.tissues, buffer_, rc);
  for (int l = 1; l < kMetricLabels; ++l)
    if (st_.tissues[uint8_t(l)].critical) critical_mask_ |= labelBit(uint8_t(l));
  makeSound();
  begin();
}

void Player::makeSound() {
  if (opts_.headless || !opts_.audio) return;
  SoundSettings ss;
  ss.synth = st_.scenario.audio;
  ss.live = true;
  ss.alsoft_conf = configPath("alsoft.conf");
  ss.warn_distance_mm = st_.scenario.warn_distance_mm;
  sound_ = std::make_unique<SoundThread>(ss, sound_params_, vessel_mm_);
}

// A fresh haptic loop over a fresh copy of the scan: the replay from its first tick.
void Player::begin() {
  loop_.reset();
  work_ = std::make_unique<Llo>(pristine_);
  loop_ = std::make_unique<HapticLoop>(device_, *work_, st_.tissues, buffer_, hc_);
  const glm::dvec3 sp = pristine_.meta().spacing_mm;
  metrics_ = std::make_unique<MetricsAccumulator>(st_.tissues, st_.initial, sp.x * sp.y * sp.z, st_.scenario.scoring);
  loop_->connect({.session_start_ns = rec_.meta.start_monotonic_ns,
                  .metrics = metrics_.get(),
                  .reset_from = &pristine_,
                  .sound = sound_ ? &sound_params_ : nullptr,
                  .sound_start_ns = rec_.meta.start_monotonic_ns});
  if (bleeding_) {
    CutRecord stale;
    while (buffer_.consumeFromField(stale)) {
    }
    field_ = std::make_unique<OperatingField>(pristine_, st_.tissues, fieldConfigFor(st_.scenario, rec_.meta.period_ns),
                                              st_.scenario.spare_bricks);
    field_picture_.publish(field_->picture(), ++pictures_);
  }
}

ReplayPlayerResult Player::run() {
  if (sound_) sound_->start();
  pace_.speed = ctl_.speed.load();
  pace_.anchor_wall = Clock::now();
  std::thread replayer([this] { replayThread(); });
  try {
    render_->run([this] { return onFrame(); });
  } catch (...) {
    stop_.store(true);
    replayer.join();
    throw;
  }
  stop_.store(true);
  replayer.join();
  if (sound_) sound_->stop();
  render_->drain();
  harvest();
  return std::move(out_);
}

void Player::replayThread() {
  while (!stop_.load()) {
    if (!takeSeek()) break;
    if (pace_.i >= rec_.ticks.size()) {
      if (sound_ && !ctl_.finished.load()) sound_params_.publish(SoundParams{});
      ctl_.finished.store(true);
      std::this_thread::sleep_for(kIdle);
      continue;
    }
    const SessionTick& t = rec_.ticks[pace_.i];
    if (!waitForDue(double(t.time_ns) * 1e-9)) continue;
    stepTick(t);
  }
}

// A seek asked for: forward runs at full speed up to it, back starts again from the
// first tick once the main thread has put the view back. False when told to stop.
bool Player::takeSeek() {
  // Not finished from the moment a seek is taken, so that the main thread never sees
  // "finished, nothing asked" in between.
  double seek = -1.0;
  if (ctl_.seek_s.load() >= 0.0) {
    ctl_.finished.store(false);
    seek = ctl_.seek_s.exchange(-1.0);
  }
  if (seek < 0.0) return true;
  const double to = std::min(seek, total_s_);
  if (pace_.i > 0 && to * 1e9 < double(rec_.ticks[pace_.i - 1].time_ns)) {
    reset_.store(kResetAsked);
    while (!stop_.load() && reset_.load() != kResetDone) std::this_thread::sleep_for(kIdle);
    reset_.store(kNoReset);
    if (stop_.load()) return false;
    begin();
    pace_.i = 0;
    out_.seeks_back++;
  } else {
    out_.seeks_forward++;
  }
  pace_.target_s = to;
  ctl_.finished.store(false);
  return true;
}

// Whether the tick at session time s is due: at once while seeking, else at its time
// on the paced clock (paused: never). Sleeps at most kIdle.
bool Player::waitForDue(double s) {
  if (pace_.target_s >= 0.0 && s < pace_.target_s) return true;
  if (pace_.target_s >= 0.0) {
    pace_.target_s = -1.0;
    pace_.reanchor(s);
  }
  const bool paused = ctl_.paused.load();
  const double want = std::clamp(ctl_.speed.load(), kMinSpeed, kMaxSpeed);
  if (paused || paused != pace_.was_paused || want != pace_.speed) {
    pace_.was_paused = paused;
    pace_.speed = want;
    pace_.reanchor(s);
    if (paused) {
      if (sound_) sound_params_.publish(SoundParams{});
      std::this_thread::sleep_for(kIdle);
      return false;
    }
  }
  const auto due = pace_.anchor_wall + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>((s - pace_.anchor_s) / pace_.speed));
  if (Clock::now() >= due) return true;
  std::this_thread::sleep_until(std::min(due, Clock::now() + kIdle));
  return false;
}

void Player::stepTick(const SessionTick& t) {
  // The render loop must take every cut: wait for room (this is not the haptic thread).
  while (!stop_.load() && !buffer_.hasRoomFromHaptic()) std::this_thread::sleep_for(kIdle);
  SessionTick o;
  loop_->step(inputOf(t, rec_.meta), 0, &o);
  // The proximity tone's distance, as the live session measured it, 50 times a second.
  if (sound_ && critical_mask_ && t.tick % 20 == 0)
    vessel_mm_.publish(distanceToLabels(*work_, glm::dvec3(o.tool_scene_mm[0], o.tool_scene_mm[1], o.tool_scene_mm[2]), critical_mask_,
                                        2.0 * st_.scenario.warn_distance_mm + 1.0));
  if (field_) {
    CutRecord r;
    while (buffer_.consumeFromField(r)) {
      field_->apply(r);
      if (r.kind == CutRecord::kField) field_picture_.publish(field_->picture(), ++pictures_);
    }
  }
  if (!sameOutputs(o, t)) {
    if (first_difference_ < 0) first_difference_ = int64_t(t.tick);
    differing_++;
  }
  ctl_.position_s.store(double(t.time_ns) * 1e-9);
  ++pace_.i;
}

bool Player::onFrame() {
  takeKeys();
  if (opts_.on_frame) opts_.on_frame(ctl_);
  if (reset_.load() == kResetAsked) {
    render_->drain();  // the old run's last cuts, then back to the start
    render_->resetTo(pristine_);
    reset_.store(kResetDone);
  }
  render_->setTitle(title());
  out_.frames++;
  // At the end: one more frame takes the last cuts; a window may stay open.
  const bool done = ctl_.finished.load() && ctl_.seek_s.load() < 0.0 && reset_.load() == kNoReset;
  if (done && (opts_.headless || opts_.exit_at_end)) return frames_after_end_++ < 1;
  frames_after_end_ = 0;
  return true;
}

// The keys drive the same controls a test does.
void Player::takeKeys() {
  const RenderLoop& r = *render_;
  if (keys_.pressed(r, LoopKey::kSpace)) ctl_.paused.store(!ctl_.paused.load());
  if (keys_.pressed(r, LoopKey::kPlus)) ctl_.speed.store(std::min(kMaxSpeed, ctl_.speed.load() * 2.0));
  if (keys_.pressed(r, LoopKey::kMinus)) ctl_.speed.store(std::max(kMinSpeed, ctl_.speed.load() / 2.0));
  if (keys_.pressed(r, LoopKey::kRight)) ctl_.seek_s.store(ctl_.position_s.load() + kStepSeconds);
  if (keys_.pressed(r, LoopKey::kLeft)) ctl_.seek_s.store(std::max(0.0, ctl_.position_s.load() - kStepSeconds));
  if (keys_.pressed(r, LoopKey::kHome)) ctl_.seek_s.store(0.0);
  if (keys_.pressed(r, LoopKey::kN)) {
    const double now = ctl_.position_s.load();
    for (const SessionEvent& e : rec_.events)
      if (flagged(e) && double(e.time_ns) * 1e-9 > now + 1e-3) {
        ctl_.seek_s.store(double(e.time_ns) * 1e-9);
        break;
      }
  }
}

std::string Player::title() const {
  char b[160];
  std::snprintf(b, sizeof b, "microsim replay: %.1f / %.1f s at %gx%s   (space pause, +/- speed, </> 5 s, N next event)",
                ctl_.position_s.load(), total_s_, ctl_.speed.load(), ctl_.paused.load() ? ", paused" : "");
  return std::string(b);
}

void Player::harvest() {
  ReplayResult& r = out_.replay;
  r.meta = rec_.meta;
  r.recorded = rec_.summary;
  r.recorded_ticks = rec_.ticks.size();
  r.events = rec_.events;
  r.ticks_differing = differing_;
  r.first_difference_tick = first_difference_;
  for (size_t i = 0; i < rec_.ticks.size(); ++i)
    if (i == 0 ? rec_.ticks[i].tick != 0 : rec_.ticks[i].tick != rec_.ticks[i - 1].tick + 1) r.gaps++;
  finishReplay(r, *loop_, *metrics_, st_, *work_, loop_->stats().edits_made);
  if (field_) finishReplayField(r, *field_, st_.scenario.scoring);
  out_.render_llo_checksum = lloChecksum(render_llo_);
}

}  // namespace

ReplayPlayerResult playReplay(const std::string& path, const ReplayPlayerOptions& opts) {
  if (!(opts.speed >= kMinSpeed && opts.speed <= kMaxSpeed)) throw InputError("--speed", "must be in 0.25..8");
  if (!(opts.from_s >= 0.0)) throw InputError("--from", "must be a time in seconds, 0 or more");
  Player player(path, opts);
  return player.run();
}

}  // namespace microsim
