#include "rt/sim/replay.h"

#include <chrono>
#include <cstring>
#include <thread>

#include "rt/haptic_loop.h"
#include "rt/record/replay_probe.h"
#include "rt/sim/scenario.h"
#include "rt/sim/simulator.h"
#include "scene/error.h"
#include "scene/llo_checksum.h"
#include "scene/tissue.h"

namespace microsim {
namespace {

// The recorded device's capabilities; the reports come from the record, not from here.
class RecordedDevice final : public Probe {
 public:
  explicit RecordedDevice(const SessionMeta& m) {
    caps_.name = m.device_name;
    caps_.max_force_n = m.max_force_n;
    caps_.max_stiffness_n_per_mm = m.max_stiffness_n_per_mm;
  }
  void open() override {}
  const ProbeCapabilities& capabilities() const noexcept override { return caps_; }
  IoStatus read(ProbeState&, int64_t) noexcept override { return IoStatus::kNoData; }
  IoStatus write(const ProbeCommand&) noexcept override { return IoStatus::kOk; }
  void setSafe() noexcept override {}

 private:
  ProbeCapabilities caps_;
};

// The tick's outputs, compared bit for bit.
bool sameOutputs(const SessionTick& a, const SessionTick& b) {
  return a.tick == b.tick && std::memcmp(a.tool_mm, b.tool_mm, sizeof a.tool_mm) == 0 &&
         std::memcmp(a.force_n, b.force_n, sizeof a.force_n) == 0 &&
         std::memcmp(a.cut_centre_mm, b.cut_centre_mm, sizeof a.cut_centre_mm) == 0 &&
         std::memcmp(&a.cut_radius_mm, &b.cut_radius_mm, sizeof a.cut_radius_mm) == 0 && a.cut_sequence == b.cut_sequence &&
         a.fault == b.fault && a.tissue == b.tissue && a.flags == b.flags;
}

}  // namespace

ReplayResult replaySession(const std::string& path, const ReplayOptions& opts) {
  if (opts.speed != 0.0 && !(opts.speed >= 0.25 && opts.speed <= 8.0)) throw InputError("--speed", "must be in 0.25..8");
  if (!(opts.from_s >= 0.0)) throw InputError("--from", "must be a time in seconds, 0 or more");
  SessionRecording rec = readSession(path);
  ReplayResult res;
  res.meta = rec.meta;
  res.recorded = rec.summary;
  res.recorded_ticks = rec.ticks.size();
  res.events = rec.events;
  if (rec.meta.scenario_json.empty()) throw InputError(path, "attribute 'scenario_json' is empty: the scenario was not recorded");
  const Scenario sc = parseScenario(rec.meta.scenario_json, rec.meta.scenario_path + " (as recorded in " + path + ")",
                                    rec.meta.config_dir);
  const TissueTable tissues = rec.meta.tissues_json.empty() ? TissueTable()
                                                            : TissueTable::parse(rec.meta.tissues_json, rec.meta.tissues_path);
  Llo llo = loadScenarioLlo(sc);
  const std::string initial_sum = lloChecksum(llo);
  if (initial_sum != rec.meta.initial_llo_checksum)
    throw InputError(path, "the scan " + sc.volume + " gives LLO checksum " + initial_sum + ", but the session started from " +
                               rec.meta.initial_llo_checksum + ": it is not the scan that was recorded");
  const LabelCounts initial = countLabels(llo);

  RecordedDevice device(rec.meta);
  SceneBuffer buffer;
  HapticConfig hc;
  hc.period_ns = rec.meta.period_ns;
  hc.tool_radius_mm = sc.tool_radius_mm;
  hc.blackbox_ticks = 16;  // nothing reads it here
  HapticLoop loop(device, llo, tissues, buffer, hc);
  loop.recordInto(nullptr, rec.meta.start_monotonic_ns);
  const glm::dvec3 sp = llo.meta().spacing_mm;
  MetricsAccumulator metrics(tissues, initial, sp.x * sp.y * sp.z, sc.scoring);
  loop.measureInto(&metrics);

  const double total_s = rec.ticks.empty() ? 0.0 : double(rec.ticks.back().time_ns) * 1e-9;
  std::optional<std::chrono::steady_clock::time_point> paced_from;  // wall time at from_s
  uint64_t prev_tick = 0;
  for (size_t i = 0; i < rec.ticks.size(); ++i) {
    const SessionTick& t = rec.ticks[i];
    if (i == 0 ? t.tick != 0 : t.tick != prev_tick + 1) res.gaps++;
    prev_tick = t.tick;
    TickInput in;
    in.now_ns = rec.meta.start_monotonic_ns + t.time_ns;
    in.dt_ns = t.dt_ns;
    in.period_error_ns = t.period_error_ns;
    in.read_status = IoStatus(t.read_status);
    in.reading = readingOf(t);
    in.paused = t.flags & kTickPaused;
    in.cut_enabled = t.flags & kTickCutEnabled;
    in.edit_room = t.flags & kTickEditRoom;
    SessionTick out;
    loop.step(in, 0, &out);
    if (!sameOutputs(out, t)) {
      if (res.first_difference_tick < 0) res.first_difference_tick = int64_t(t.tick);
      res.ticks_differing++;
    }
    CutRecord r;
    while (buffer.consumeEditFromRender(r)) {
    }
    const double s = double(t.time_ns) * 1e-9;
    if (opts.speed > 0.0 && s >= opts.from_s) {
      if (!paced_from) paced_from = std::chrono::steady_clock::now();
      std::this_thread::sleep_until(*paced_from + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                      std::chrono::duration<double>((s - opts.from_s) / opts.speed)));
    }
    if (opts.on_progress && i % 1000 == 0) opts.on_progress(s, total_s);
  }
  res.ticks = loop.stats().ticks;
  res.edits = buffer.editsSent();
  res.llo_checksum = lloChecksum(llo);
  res.score = computeScore(loop.stats().removed, initial, tissues, sp.x * sp.y * sp.z);
  res.metrics = metrics.total();
  res.metric_windows = metrics.windows();
  res.score.score = res.metrics.composite;
  for (int l = 0; l < kMetricLabels; ++l) res.tissue_names.push_back(tissues[uint8_t(l)].name);
  return res;
}

}  // namespace microsim
