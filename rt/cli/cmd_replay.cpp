// microsim replay: a recorded session run again through the same haptic step, to check
// that it ends where the live session did (and, with --speed, to watch it in time).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "rt/cli/cli_common.h"
#include "rt/cli/metrics_json.h"
#include "rt/cli/progress.h"
#include "rt/sim/replay.h"
#include "scene/error.h"

namespace microsim::cli {
namespace {

struct ReplayArgs {
  std::string file;
  bool headless = false, json = false, quiet = false;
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
  c->add_flag("--headless", a->headless, "no window: replay and compare the end state (the only mode this build has)");
  c->add_option("--speed", a->speed, "pace the replay at X times real time (0.25 .. 8; default: as fast as it goes)");
  c->add_option("--from", a->from, "pace from this session time [s] on (what comes before is replayed at full speed)");
  c->add_flag("--json", a->json, "print the outcome as JSON");
  c->add_flag("--quiet", a->quiet, "no progress line");
  c->callback([&run, a] {
    run = [a] {
      if (!a->headless)
        throw InputError("replay", "replay in a window (the timeline) is not built yet: add --headless");
      Progress progress("replay", 0.0, "s", progressMode(a->quiet, a->json));
      ReplayOptions o;
      o.speed = a->speed;
      o.from_s = a->from;
      o.on_progress = [&progress](double done, double total) {
        progress.setTotal(total);
        progress.update(done);
      };
      const ReplayResult r = replaySession(a->file, o);
      progress.finish(r.recorded_ticks ? double(r.recorded_ticks) * double(r.meta.period_ns) * 1e-9 : 0.0);
      const auto& rec = r.recorded;
      nlohmann::json j = {
          {"recording", a->file},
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
          {"match", r.matches()},
          {"metrics", metricsJson(r.metrics, r.tissue_names)},
          {"metric_windows", metricWindowsJson(r.metric_windows, r.tissue_names)}};
      if (a->json) {
        std::printf("%s\n", j.dump().c_str());
      } else {
        std::printf("replayed %llu of %llu recorded ticks (%s, trainee %s)\n", (unsigned long long)r.ticks,
                    (unsigned long long)r.recorded_ticks, r.meta.scenario_path.c_str(), r.meta.trainee.c_str());
        std::printf("LLO checksum %s, score %.6g\n", r.llo_checksum.c_str(), r.score.score);
        std::printf("metrics: %s\n", metricsLine(r.metrics).c_str());
        for (const SessionEvent& e : r.events) {
          const std::string kind = e.kind;
          if (kind == "over-limit" || kind == "critical-contact" || kind == "fault" || kind == "dropped")
            std::printf("  %8.3f s  %-16s %s\n", double(e.time_ns) * 1e-9, e.kind, e.detail);
        }
        if (!rec) {
          std::printf("the session did not end cleanly (killed?): no recorded end state to compare with\n");
        } else {
          std::printf("recorded:     %s, score %.6g\n", rec->final_llo_checksum.c_str(), rec->score);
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
