// microsim replay: a recorded session run again through the same haptic step, to check
// that it ends where the live session did (and, with --speed, to watch it in time).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "rt/cli/cli_common.h"
#include "rt/cli/metrics_json.h"
#include "rt/cli/progress.h"
#include "rt/sim/replay.h"
#include "rt/sim/replay_player.h"
#include "scene/error.h"

namespace microsim::cli {
namespace {

struct ReplayArgs {
  std::string file, audio_out, audio = "on";
  bool headless = false, json = false, quiet = false, exit_at_end = false;
  double speed = 0.0, from = 0.0;
};

nlohmann::json optionalText(const std::optional<SessionSummary>& s, const std::string SessionSummary::*field) {
  return s ? nlohmann::json((*s).*field) : nlohmann::json(nullptr);
}

// Every recorded event with its time: the ones the metrics flag (over-limit,
// critical-contact), faults, pauses; `replay --from T` starts watching at one.
nlohmann::json events(const std::vector<SessionEvent>& ev) {
  nlohmann::json j = nlohmann::json::array();
  for (const SessionEvent& e : ev)
    j.push_back({{"time_s", double(e.time_ns) * 1e-9}, {"tick", e.tick}, {"kind", e.kind}, {"detail", e.detail}});
  return j;
}

}  // namespace

void addReplayCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<ReplayArgs>();
  CLI::App* c = app.add_subcommand("replay", "replay a recorded session (run --record FILE) through the same haptic step");
  c->add_option("file", a->file, "the recording (.h5)")->required();
  c->add_flag("--headless", a->headless, "no window: replay as fast as it goes (or --speed X) and compare the end state");
  c->add_option("--speed", a->speed,
                "times real time, 0.25 .. 8 (window default 1; headless default: as fast as it goes)");
  c->add_option("--from", a->from, "start watching at this session time [s] (what comes before runs at full speed)");
  c->add_flag("--exit-at-end", a->exit_at_end, "window: close at the end (default: stay, paused at the end, until closed)");
  c->add_flag("--json", a->json, "print the outcome as JSON");
  c->add_flag("--quiet", a->quiet, "no progress line");
  c->add_option("--audio", a->audio, "a window: play the session's sound, on (default) or off");
  c->add_option("--audio-out", a->audio_out, "with --headless: write the session's sound to FILE.wav, on its own clock");
  c->callback([&run, a] {
    run = [a] {
      Progress progress("replay", 0.0, "s", progressMode(a->quiet, a->json));
      ReplayResult r;
      nlohmann::json window = nullptr;
      if (!a->audio_out.empty() && !a->headless)
        throw InputError("--audio-out", "needs --headless (the window's replay does not play sound yet)");
      if (a->headless) {
        ReplayOptions o;
        o.audio_out = a->audio_out;
        o.speed = a->speed;
        o.from_s = a->from;
        o.on_progress = [&progress](double done, double total) {
          progress.setTotal(total);
          progress.update(done);
        };
        r = replaySession(a->file, o);
      } else {
        ReplayPlayerOptions o;
        o.speed = a->speed > 0.0 ? a->speed : 1.0;
        o.from_s = a->from;
        o.exit_at_end = a->exit_at_end;
        if (a->audio != "on" && a->audio != "off") throw InputError("--audio", "'" + a->audio + "' is not on or off");
        o.audio = a->audio == "on";
        o.on_frame = [&progress](ReplayControl& ctl) { progress.update(ctl.position_s.load()); };
        const ReplayPlayerResult p = playReplay(a->file, o);
        r = p.replay;
        window = {{"frames", p.frames},
                  {"seeks_back", p.seeks_back},
                  {"seeks_forward", p.seeks_forward},
                  {"render_llo_checksum", p.render_llo_checksum}};
      }
      progress.finish(r.recorded_ticks ? double(r.recorded_ticks) * double(r.meta.period_ns) * 1e-9 : 0.0);
      const auto& rec = r.recorded;
      nlohmann::json j = {
          {"recording", a->file},
          {"audio_seconds", r.audio_seconds},
          {"trainee", r.meta.trainee},
          {"scenario", r.meta.scenario_path},
          {"device", r.meta.device},
          {"complete", rec.has_value()},
          {"ticks", r.ticks},
          {"recorded_ticks", r.recorded_ticks},
          {"dropped_ticks", rec ? nlohmann::json(rec->dropped_ticks) : nlohmann::json(nullptr)},
          {"gaps", r.gaps},
          {"events", events(r.events)},
          {"edits", r.edits},
          {"ticks_differing", r.ticks_differing},
          {"first_difference_tick", r.first_difference_tick},
          {"llo_checksum", r.llo_checksum},
          {"recorded_llo_checksum", optionalText(rec, &SessionSummary::final_llo_checksum)},
          {"score", r.score.score},
          {"recorded_score", rec ? nlohmann::json(rec->score) : nlohmann::json(nullptr)},
          {"tumour_removed_fraction", r.score.tumour_removed_fraction},
          {"field_checksum", r.field ? nlohmann::json(r.field_checksum) : nlohmann::json(nullptr)},
          {"recorded_field_checksum", rec && !rec->final_field_checksum.empty() ? nlohmann::json(rec->final_field_checksum)
                                                                                 : nlohmann::json(nullptr)},
          {"field_match", r.fieldMatches()},
          {"bleeding", r.field ? fieldJson(r.field_metrics, {}, r.field_checksum, r.tissue_names) : nullptr},
          {"match", r.matches()},
          {"window", window},
          {"metrics", metricsJson(r.metrics, r.tissue_names)},
          {"metric_windows", metricWindowsJson(r.metric_windows, r.tissue_names)}};
      if (a->json) {
        std::printf("%s\n", j.dump().c_str());
      } else {
        std::printf("replayed %llu of %llu recorded ticks (%s, trainee %s)\n", (unsigned long long)r.ticks,
                    (unsigned long long)r.recorded_ticks, r.meta.scenario_path.c_str(), r.meta.trainee.c_str());
        std::printf("LLO checksum %s, score %.6g\n", r.llo_checksum.c_str(), r.score.score);
        std::printf("metrics: %s\n", metricsLine(r.metrics).c_str());
        if (r.field) std::printf("field checksum %s: %s\n", r.field_checksum.c_str(), fieldLine(r.field_metrics).c_str());
        for (const SessionEvent& e : r.events) {
          const std::string kind = e.kind;
          if (kind == "over-limit" || kind == "critical-contact" || kind == "fault" || kind == "dropped")
            std::printf("  %8.3f s  %-16s %s\n", double(e.time_ns) * 1e-9, e.kind, e.detail);
        }
        if (!rec) {
          std::printf("the session did not end cleanly (killed?): no recorded end state to compare with\n");
        } else {
          std::printf("recorded:     %s, score %.6g\n", rec->final_llo_checksum.c_str(), rec->score);
          if (!rec->final_field_checksum.empty()) std::printf("recorded field checksum %s\n", rec->final_field_checksum.c_str());
          std::printf("%s\n", r.matches() ? "bit-identical to the live session"
                                          : "DIFFERENT from the live session (see ticks_differing in --json)");
        }
      }
      if (!rec) return kExitOk;
      return r.matches() ? kExitOk : kExitFailure;
    };
  });
}

}  // namespace microsim::cli
