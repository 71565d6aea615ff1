#include "rt/sim/replay.h"

#include "rt/sim/replay_state.h"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

#include "rt/audio/sound_track.h"
#include "rt/haptic_loop.h"
#include "rt/record/replay_probe.h"
#include "rt/sim/scenario.h"
#include "rt/sim/simulator.h"
#include "rt/sim/view_setup.h"
#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/llo_checksum.h"
#include "scene/proximity.h"
#include "scene/tissue.h"

namespace microsim {
bool sameOutputs(const SessionTick& a, const SessionTick& b) {
  return a.tick == b.tick && std::memcmp(a.tool_scene_mm, b.tool_scene_mm, sizeof a.tool_scene_mm) == 0 &&
         std::memcmp(a.force_scene_n, b.force_scene_n, sizeof a.force_scene_n) == 0 &&
         std::memcmp(a.cut_centre_scene_mm, b.cut_centre_scene_mm, sizeof a.cut_centre_scene_mm) == 0 &&
         std::memcmp(&a.cut_radius_mm, &b.cut_radius_mm, sizeof a.cut_radius_mm) == 0 && a.cut_sequence == b.cut_sequence &&
         a.fault == b.fault && a.tissue == b.tissue && a.flags == b.flags && a.events == b.events && a.tool == b.tool;
}

TickInput inputOf(const SessionTick& t, const SessionMeta& m) {
  TickInput in;
  in.now_ns = m.start_monotonic_ns + t.time_ns;
  in.dt_ns = t.dt_ns;
  in.period_error_ns = t.period_error_ns;
  in.read_status = IoStatus(t.read_status);
  in.reading = readingOf(t);
  in.paused = t.flags & kTickPaused;
  in.cut_enabled = t.flags & kTickCutEnabled;
  in.edit_room = t.flags & kTickEditRoom;
  in.reset = t.events & kTickReset;
  in.irrigate = t.events & kTickIrrigate;
  in.tool = t.tool;
  return in;
}

static std::vector<std::string> recordingRoots(const std::string& path) {
  std::string here = std::filesystem::absolute(path).parent_path().string();
  return {std::move(here), configPath(""), "/usr/share"};
}

ReplayStart replayStartOf(const SessionRecording& rec, const std::string& path, int depth) {
  if (depth > 16) throw InputError(path, "recordings taken over from one another more than 16 deep");
  const SessionMeta& m = rec.meta;
  if (m.scenario_json.empty()) throw InputError(path, "attribute 'scenario_json' is empty: the scenario was not recorded");
  // A recording names files on the station that made it: each must lie in the
  // recording's own folder, this station's config folder or its packaged data.
  const std::vector<std::string> roots = recordingRoots(path);
  if (!m.branched_from.empty()) {
    const std::vector<std::string> rest(roots.begin() + 1, roots.end());
    const std::string from = resolveInsidePath(m.branched_from, roots.front(), path, "branched_from", rest);
    BranchPoint bp = branchPoint(from, m.branched_at_s, depth + 1);
    if (bp.llo_checksum != m.initial_llo_checksum)
      throw InputError(path, "taken over from " + m.branched_from + " at " + std::to_string(m.branched_at_s) +
                                 " s, but that recording reaches LLO checksum " + bp.llo_checksum + " there, not " +
                                 m.initial_llo_checksum + ": it is not the recording this session branched from");
    return ReplayStart{std::move(bp.scenario), std::move(bp.tissues), std::move(bp.llo), bp.initial, true, bp.tool_scene_mm};
  }
  std::optional<InstrumentTable> instruments;
  if (!m.instruments_json.empty()) instruments = InstrumentTable::parse(m.instruments_json, m.instruments_path + " (as recorded in " + path + ")");
  Scenario sc = parseScenario(m.scenario_json, m.scenario_path + " (as recorded in " + path + ")", m.config_dir,
                              instruments ? &*instruments : nullptr, &roots);
  TissueTable tissues = m.tissues_json.empty() ? TissueTable() : TissueTable::parse(m.tissues_json, m.tissues_path);
  Llo llo = loadScenarioLlo(sc);
  const std::string sum = lloChecksum(llo);
  if (sum != m.initial_llo_checksum)
    throw InputError(path, "the scan " + sc.volume + " gives LLO checksum " + sum + ", but the session started from " +
                               m.initial_llo_checksum + ": it is not the scan that was recorded");
  const LabelCounts initial = countLabels(llo);
  return ReplayStart{std::move(sc), std::move(tissues), std::move(llo), initial};
}

HapticConfig replayConfigFor(const SessionMeta& m, const ReplayStart& st) {
  HapticConfig hc;
  hc.period_ns = m.period_ns;
  toolsInto(hc, st.scenario, st.llo.meta());
  hc.blackbox_ticks = 16;  // nothing reads it here
  hc.has_start_tool = st.has_start_tool;
  hc.start_tool_mm = st.start_tool_mm;
  hc.field_step_ticks = st.scenario.bleeding.enabled ? st.scenario.bleeding.step_ticks : 0;
  return hc;
}

BranchPoint branchPoint(const std::string& path, double at_s, int depth) {
  if (!(at_s >= 0.0)) throw InputError("--at", "must be a session time in seconds, 0 or more");
  const SessionRecording rec = readSession(path);
  if (!rec.ticks.empty() && at_s * 1e9 > double(rec.ticks.back().time_ns))
    throw InputError("--at", std::to_string(at_s) + " s is after the end of " + path + " (" +
                                 std::to_string(double(rec.ticks.back().time_ns) * 1e-9) + " s)");
  ReplayStart st = replayStartOf(rec, path, depth);
  RecordedDevice device(rec.meta);
  SceneBuffer buffer;
  HapticLoop loop(device, st.llo, st.tissues, buffer, replayConfigFor(rec.meta, st));
  const Llo reset_snapshot = st.llo;  // what the session's resets went back to
  loop.connect({.session_start_ns = rec.meta.start_monotonic_ns, .reset_from = &reset_snapshot});
  BranchPoint bp;
  bp.tool_scene_mm = st.has_start_tool ? st.start_tool_mm : glm::dvec3(0.0);
  for (const SessionTick& t : rec.ticks) {
    if (double(t.time_ns) > at_s * 1e9) break;
    SessionTick out;
    loop.step(inputOf(t, rec.meta), 0, &out);
    bp.tool_scene_mm = {out.tool_scene_mm[0], out.tool_scene_mm[1], out.tool_scene_mm[2]};
    CutRecord r;
    while (buffer.consumeEditFromRender(r)) {
    }
  }
  bp.ticks = loop.stats().ticks;
  bp.llo_checksum = lloChecksum(st.llo);
  bp.scenario = std::move(st.scenario);
  bp.tissues = std::move(st.tissues);
  bp.llo = std::move(st.llo);
  bp.initial = st.initial;
  bp.at_s = at_s;
  bp.meta = rec.meta;
  return bp;
}

ReplayResult replaySession(const std::string& path, const ReplayOptions& opts) {
  if (opts.speed != 0.0 && !(opts.speed >= 0.25 && opts.speed <= 8.0)) throw InputError("--speed", "must be in 0.25..8");
  if (!(opts.from_s >= 0.0)) throw InputError("--from", "must be a time in seconds, 0 or more");
  SessionRecording rec = readSession(path);
  ReplayResult res;
  res.meta = rec.meta;
  res.recorded = rec.summary;
  res.recorded_ticks = rec.ticks.size();
  res.events = rec.events;
  ReplayStart st = replayStartOf(rec, path, 0);
  const TissueTable& tissues = st.tissues;

  RecordedDevice device(rec.meta);
  SceneBuffer buffer;
  HapticLoop loop(device, st.llo, tissues, buffer, replayConfigFor(rec.meta, st));
  const Llo reset_snapshot = st.llo;
  HapticSinks sinks{.session_start_ns = rec.meta.start_monotonic_ns, .reset_from = &reset_snapshot};
  // The operating field, on the same records in the same order: it ends where the
  // session's did, bit for bit.
  std::optional<OperatingField> field;
  LatestValue<double> suction_fluid;  // the sound's: the aspirator in blood
  sinks.sound_fluid = &suction_fluid;
  if (st.scenario.bleeding.enabled) {
    buffer.enableField();
    field.emplace(reset_snapshot, tissues, fieldConfigFor(st.scenario, rec.meta.period_ns), st.scenario.spare_bricks);
  }
  const glm::dvec3 sp = st.llo.meta().spacing_mm;
  MetricsAccumulator metrics(tissues, st.initial, sp.x * sp.y * sp.z, st.scenario.scoring);
  sinks.metrics = &metrics;

  // The session's sound, rendered on its own clock from the same steps: the same
  // recording gives the same file.
  std::optional<SoundTrack> track;
  LatestValue<SoundParams> sound;
  uint32_t critical_mask = 0;
  if (!opts.audio_out.empty()) {
    track.emplace(st.scenario.audio, opts.audio_out, st.scenario.warn_distance_mm);
    sinks.sound = &sound;
    sinks.sound_start_ns = rec.meta.start_monotonic_ns;
    for (int l = 1; l < kMetricLabels; ++l)
      if (tissues[uint8_t(l)].critical) critical_mask |= labelBit(uint8_t(l));
  }
  loop.connect(sinks);
  const double total_s = rec.ticks.empty() ? 0.0 : double(rec.ticks.back().time_ns) * 1e-9;
  std::optional<std::chrono::steady_clock::time_point> paced_from;  // wall time at from_s
  uint64_t prev_tick = 0;
  for (size_t i = 0; i < rec.ticks.size(); ++i) {
    const SessionTick& t = rec.ticks[i];
    if (i == 0 ? t.tick != 0 : t.tick != prev_tick + 1) res.gaps++;
    prev_tick = t.tick;
    SessionTick out;
    loop.step(inputOf(t, rec.meta), 0, &out);
    if (!sameOutputs(out, t)) {
      if (res.first_difference_tick < 0) res.first_difference_tick = int64_t(t.tick);
      res.ticks_differing++;
    }
    CutRecord r;
    while (buffer.consumeEditFromRender(r)) {
    }
    if (field) {
      while (buffer.consumeFromField(r)) field->apply(r);
      suction_fluid.publish(field->suctionInFluid());
    }
    SoundParams p;
    if (track && sound.read(p) && track->due(p)) {
      const glm::dvec3 tip(out.tool_scene_mm[0], out.tool_scene_mm[1], out.tool_scene_mm[2]);
      const double warn = st.scenario.warn_distance_mm;
      track->advanceTo(p, critical_mask ? distanceToLabels(st.llo, tip, critical_mask, 2.0 * warn + 1.0) : -1.0);
    }
    const double s = double(t.time_ns) * 1e-9;
    if (opts.speed > 0.0 && s >= opts.from_s) {
      if (!paced_from) paced_from = std::chrono::steady_clock::now();
      std::this_thread::sleep_until(*paced_from + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                      std::chrono::duration<double>((s - opts.from_s) / opts.speed)));
    }
    if (opts.on_progress && i % 1000 == 0) opts.on_progress(s, total_s);
  }
  finishReplay(res, loop, metrics, st, st.llo, buffer.editsSent());
  if (field) finishReplayField(res, *field, st.scenario.scoring);
  if (track) {
    if (!track->finish()) throw std::runtime_error("writing " + opts.audio_out + " failed (disk full?)");
    res.audio_seconds = double(track->samples()) / SoundTrack::kSampleRate;
  }
  return res;
}

void finishReplayField(ReplayResult& res, const OperatingField& field, const ScoringConfig& scoring) {
  res.field = true;
  res.field_metrics = field.metrics();
  res.field_checksum = field.checksum();
  addBloodLoss(res.metrics, res.field_metrics.blood_loss_ml, scoring);
  res.score.score = res.metrics.composite;
}

void finishReplay(ReplayResult& res, const HapticLoop& loop, const MetricsAccumulator& metrics, const ReplayStart& st,
                  const Llo& llo, uint64_t edits) {
  const glm::dvec3 sp = llo.meta().spacing_mm;
  res.ticks = loop.stats().ticks;
  res.edits = edits;
  res.llo_checksum = lloChecksum(llo);
  res.score = computeScore(loop.stats().removed, st.initial, st.tissues, sp.x * sp.y * sp.z);
  res.metrics = metrics.total();
  res.metric_windows = metrics.windows();
  res.score.score = res.metrics.composite;
  for (int l = 0; l < kMetricLabels; ++l) res.tissue_names.push_back(st.tissues[uint8_t(l)].name);
}

}  // namespace microsim
