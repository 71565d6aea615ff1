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

}  // namespace

ReplayPlayerResult playReplay(const std::string& path, const ReplayPlayerOptions& opts) {
  if (!(opts.speed >= kMinSpeed && opts.speed <= kMaxSpeed)) throw InputError("--speed", "must be in 0.25..8");
  if (!(opts.from_s >= 0.0)) throw InputError("--from", "must be a time in seconds, 0 or more");
  const SessionRecording rec = readSession(path);
  ReplayStart st = replayStartOf(rec, path);
  const Llo pristine = st.llo;  // what a backward seek starts again from
  Llo render_llo = st.llo;
  ReplayControl own;
  ReplayControl& ctl = opts.control ? *opts.control : own;
  ctl.speed.store(opts.speed);
  ctl.finished.store(false);
  if (opts.from_s > 0.0) ctl.seek_s.store(opts.from_s);
  const double total_s = rec.ticks.empty() ? 0.0 : double(rec.ticks.back().time_ns) * 1e-9;

  SceneBuffer buffer;
  RenderLoopConfig rc = sceneRenderConfig(st.scenario, render_llo.meta(), opts.headless, Lighting{.on = true});
  rc.reset_llo = &pristine;  // a recorded reset puts the view back here
  // The operating field, stepped on the replay thread from the same records: the blood
  // as the session had it, in the view.
  const bool bleeding = st.scenario.bleeding.enabled;
  LatestPicture<FieldVoxel> field_picture;
  if (bleeding) {
    buffer.enableField();
    rc.field = &field_picture;
  }
  RenderLoop render(render_llo, st.tissues, buffer, rc);

  // The replay thread's state; read by the main thread only after join.
  RecordedDevice device(rec.meta);
  const HapticConfig hc = replayConfigFor(rec.meta, st);
  const glm::dvec3 sp = pristine.meta().spacing_mm;
  std::unique_ptr<Llo> work;
  std::unique_ptr<HapticLoop> loop;
  std::unique_ptr<MetricsAccumulator> metrics;
  std::unique_ptr<OperatingField> field;
  uint64_t pictures = 0;  // published: the count, so that a new field's pictures are always newer
  // The session's sound, as the replayed steps make it (the window only); silent while
  // paused and at the end.
  LatestValue<SoundParams> sound_params;
  LatestValue<double> vessel_mm;  // the tip's distance to the vessel, from the replay thread: the proximity tone
  uint32_t critical_mask = 0;
  for (int l = 1; l < kMetricLabels; ++l)
    if (st.tissues[uint8_t(l)].critical) critical_mask |= labelBit(uint8_t(l));
  const double warn_mm = st.scenario.warn_distance_mm;
  std::unique_ptr<SoundThread> sound;
  if (!opts.headless && opts.audio) {
    SoundSettings ss;
    ss.synth = st.scenario.audio;
    ss.live = true;
    ss.alsoft_conf = configPath("alsoft.conf");
    ss.warn_distance_mm = st.scenario.warn_distance_mm;
    sound = std::make_unique<SoundThread>(ss, sound_params, vessel_mm);
  }
  auto begin = [&] {
    loop.reset();
    work = std::make_unique<Llo>(pristine);
    loop = std::make_unique<HapticLoop>(device, *work, st.tissues, buffer, hc);
    loop->recordInto(nullptr, rec.meta.start_monotonic_ns);
    loop->resetFrom(&pristine);
    metrics = std::make_unique<MetricsAccumulator>(st.tissues, st.initial, sp.x * sp.y * sp.z, st.scenario.scoring);
    loop->measureInto(metrics.get());
    if (sound) loop->publishSoundInto(&sound_params, rec.meta.start_monotonic_ns);
    if (bleeding) {
      CutRecord stale;
      while (buffer.consumeFromField(stale)) {
      }
      field = std::make_unique<OperatingField>(pristine, st.tissues, fieldConfigFor(st.scenario, rec.meta.period_ns),
                                               st.scenario.spare_bricks);
      field_picture.publish(field->picture(), ++pictures);
    }
  };
  begin();
  if (sound) sound->start();

  ReplayPlayerResult out;
  std::atomic<int> reset{kNoReset};
  std::atomic<bool> stop{false};
  uint64_t differing = 0;
  int64_t first_difference = -1;
  std::thread replayer([&] {
    size_t i = 0;
    double target_s = -1.0;  // running at full speed up to here
    double anchor_s = 0.0, speed = ctl.speed.load();
    Clock::time_point anchor_wall = Clock::now();
    bool was_paused = false;
    auto reanchor = [&](double s) {
      anchor_s = s;
      anchor_wall = Clock::now();
    };
    while (!stop.load()) {
      // Not finished from the moment a seek is taken, so that the main thread never
      // sees "finished, nothing asked" in between.
      double seek = -1.0;
      if (ctl.seek_s.load() >= 0.0) {
        ctl.finished.store(false);
        seek = ctl.seek_s.exchange(-1.0);
      }
      if (seek >= 0.0) {
        const double to = std::min(seek, total_s);
        if (i > 0 && to * 1e9 < double(rec.ticks[i - 1].time_ns)) {
          reset.store(kResetAsked);
          while (!stop.load() && reset.load() != kResetDone) std::this_thread::sleep_for(kIdle);
          reset.store(kNoReset);
          if (stop.load()) break;
          begin();
          i = 0;
          out.seeks_back++;
        } else {
          out.seeks_forward++;
        }
        target_s = to;
        ctl.finished.store(false);
      }
      if (i >= rec.ticks.size()) {
        if (sound && !ctl.finished.load()) sound_params.publish(SoundParams{});
        ctl.finished.store(true);
        std::this_thread::sleep_for(kIdle);
        continue;
      }
      const SessionTick& t = rec.ticks[i];
      const double s = double(t.time_ns) * 1e-9;
      const bool fast = target_s >= 0.0 && s < target_s;
      if (!fast) {
        if (target_s >= 0.0) {
          target_s = -1.0;
          reanchor(s);
        }
        const bool paused = ctl.paused.load();
        const double want = std::clamp(ctl.speed.load(), kMinSpeed, kMaxSpeed);
        if (paused || paused != was_paused || want != speed) {
          was_paused = paused;
          speed = want;
          reanchor(s);
          if (paused) {
            if (sound) sound_params.publish(SoundParams{});
            std::this_thread::sleep_for(kIdle);
            continue;
          }
        }
        const auto due = anchor_wall + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>((s - anchor_s) / speed));
        if (Clock::now() < due) {
          std::this_thread::sleep_until(std::min(due, Clock::now() + kIdle));
          continue;
        }
      }
      // The render loop must take every cut: wait for room (this is not the haptic thread).
      while (!stop.load() && !buffer.hasRoomFromHaptic()) std::this_thread::sleep_for(kIdle);
      SessionTick o;
      loop->step(inputOf(t, rec.meta), 0, &o);
      // The proximity tone's distance, as the live session measured it, 50 times a second.
      if (sound && critical_mask && t.tick % 20 == 0)
        vessel_mm.publish(distanceToLabels(*work, glm::dvec3(o.tool_mm[0], o.tool_mm[1], o.tool_mm[2]), critical_mask,
                                           2.0 * warn_mm + 1.0));
      if (field) {
        CutRecord r;
        while (buffer.consumeFromField(r)) {
          field->apply(r);
          if (r.kind == CutRecord::kField) field_picture.publish(field->picture(), ++pictures);
        }
      }
      if (!sameOutputs(o, t)) {
        if (first_difference < 0) first_difference = int64_t(t.tick);
        differing++;
      }
      ctl.position_s.store(s);
      ++i;
    }
  });

  Keys keys;
  int frames_after_end = 0;
  auto titleFor = [&] {
    char b[160];
    std::snprintf(b, sizeof b, "microsim replay: %.1f / %.1f s at %gx%s   (space pause, +/- speed, </> 5 s, N next event)",
                  ctl.position_s.load(), total_s, ctl.speed.load(), ctl.paused.load() ? ", paused" : "");
    return std::string(b);
  };
  try {
    render.run([&] {
      // The keys drive the same controls a test does.
      if (keys.pressed(render, LoopKey::kSpace)) ctl.paused.store(!ctl.paused.load());
      if (keys.pressed(render, LoopKey::kPlus)) ctl.speed.store(std::min(kMaxSpeed, ctl.speed.load() * 2.0));
      if (keys.pressed(render, LoopKey::kMinus)) ctl.speed.store(std::max(kMinSpeed, ctl.speed.load() / 2.0));
      if (keys.pressed(render, LoopKey::kRight)) ctl.seek_s.store(ctl.position_s.load() + kStepSeconds);
      if (keys.pressed(render, LoopKey::kLeft)) ctl.seek_s.store(std::max(0.0, ctl.position_s.load() - kStepSeconds));
      if (keys.pressed(render, LoopKey::kHome)) ctl.seek_s.store(0.0);
      if (keys.pressed(render, LoopKey::kN)) {
        const double now = ctl.position_s.load();
        for (const SessionEvent& e : rec.events)
          if (flagged(e) && double(e.time_ns) * 1e-9 > now + 1e-3) {
            ctl.seek_s.store(double(e.time_ns) * 1e-9);
            break;
          }
      }
      if (opts.on_frame) opts.on_frame(ctl);
      if (reset.load() == kResetAsked) {
        render.drain();  // the old run's last cuts, then back to the start
        render.resetTo(pristine);
        reset.store(kResetDone);
      }
      render.setTitle(titleFor());
      out.frames++;
      // At the end: one more frame takes the last cuts; a window may stay open.
      const bool done = ctl.finished.load() && ctl.seek_s.load() < 0.0 && reset.load() == kNoReset;
      if (done && (opts.headless || opts.exit_at_end)) return frames_after_end++ < 1;
      frames_after_end = 0;
      return true;
    });
  } catch (...) {
    stop.store(true);
    replayer.join();
    throw;
  }
  stop.store(true);
  replayer.join();
  if (sound) sound->stop();
  render.drain();
  out.replay.meta = rec.meta;
  out.replay.recorded = rec.summary;
  out.replay.recorded_ticks = rec.ticks.size();
  out.replay.events = rec.events;
  out.replay.ticks_differing = differing;
  out.replay.first_difference_tick = first_difference;
  for (size_t i = 0; i < rec.ticks.size(); ++i)
    if (i == 0 ? rec.ticks[i].tick != 0 : rec.ticks[i].tick != rec.ticks[i - 1].tick + 1) out.replay.gaps++;
  finishReplay(out.replay, *loop, *metrics, st, *work, loop->stats().edits_made);
  if (field) finishReplayField(out.replay, *field, st.scenario.scoring);
  out.render_llo_checksum = lloChecksum(render_llo);
  return out;
}

}  // namespace microsim
