// microsim results: the sessions stored in the results database, per trainee, as a
// table, JSON or CSV; and marking a trainee as an expert (the reference set).
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "rt/cli/cli_common.h"
#include "rt/results/learning_curves.h"
#include "rt/results/results_db.h"
#include "scene/error.h"

namespace microsim::cli {
namespace {

struct ResultsCommandArgs {
  std::string results, trainee, expert, not_expert, plot;
  bool json = false, csv = false;
};

// RFC 4180: quoted when it holds a comma, a quote or a line break; quotes doubled.
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// The reference sessions scored by the same composite as r (docs/METRICS.md).
std::vector<SessionRow> sameFormula(const SessionRow& r, const std::vector<SessionRow>& reference) {
  std::vector<SessionRow> out;
  for (const SessionRow& x : reference)
    if (x.score_formula == r.score_formula) out.push_back(x);
  return out;
}

// Each metric's percentile against the trainee's reference set (null without one); the
// score's against the sessions scored by the same formula only.
nlohmann::json percentiles(const SessionRow& r, const std::vector<SessionRow>& reference) {
  nlohmann::json p = nlohmann::json::object();
  const std::vector<SessionRow> scored_alike = sameFormula(r, reference);
  for (const Metric& m : sessionMetrics()) {
    const double v = percentileAgainst(m, m.value(r), std::string(m.name) == "score" ? scored_alike : reference);
    p[m.name] = v < 0.0 ? nlohmann::json(nullptr) : nlohmann::json(v);
  }
  return p;
}

nlohmann::json toJson(const SessionRow& r, bool expert, const std::vector<SessionRow>& reference) {
  return {{"id", r.id},
          {"trainee", r.trainee},
          {"expert", expert},
          {"started_at", r.started_at},
          {"scenario", r.scenario},
          {"volume", r.volume},
          {"device", r.device},
          {"seconds", r.seconds},
          {"metrics",
           {{"tumour_removed_fraction", r.tumour_removed_fraction},
            {"tumour_removed_mm3", r.tumour_removed_mm3},
            {"healthy_removed_mm3", r.healthy_removed_mm3},
            {"approach_removed_mm3", r.approach_removed_mm3},
            {"score", r.score},
            {"edits", r.edits},
            {"edits_lost", r.edits_lost},
            {"period_error_p99_us", r.period_error_p99_us},
            {"quality", r.quality},
            {"safety", r.safety},
            {"efficiency", r.efficiency},
            {"critical_contacts", r.critical_contacts},
            {"critical_contact_s", r.critical_contact_s},
            {"max_force_n", r.max_force_n},
            {"mean_force_n", r.mean_force_n},
            {"over_limit_s", r.over_limit_s},
            {"path_length_mm", r.path_length_mm},
            {"cut_activations", r.cut_activations},
            {"blood_loss_ml", r.blood_loss_ml},
            {"mean_time_to_control_s", r.mean_control_s},
            {"tumour_hidden_s", r.tumour_hidden_s},
            {"sources_opened", r.sources_opened},
            {"sources_open", r.sources_open}}},
          {"score_formula", r.score_formula},
          {"percentiles", percentiles(r, reference)},
          {"reference_sessions", reference.size()},
          {"recording", r.recording_path},
          {"recording_checksum", r.recording_checksum}};
}

}  // namespace

void addResultsCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<ResultsCommandArgs>();
  CLI::App* c = app.add_subcommand("results", "list the training sessions stored in the results database");
  c->add_option("--results", a->results, "results database: a SQLite file (default " + ResultsDb::defaultPath() + ")");
  c->add_option("--trainee", a->trainee, "only this trainee's sessions");
  c->add_option("--mark-expert", a->expert, "mark this trainee as an expert (their sessions are the reference)");
  c->add_option("--unmark-expert", a->not_expert, "mark this trainee as not an expert");
  c->add_flag("--json", a->json, "print the sessions as JSON");
  c->add_flag("--csv", a->csv, "print the sessions as CSV (RFC 4180)");
  c->add_option("--plot", a->plot, "with --trainee: write the trainee's learning curves per metric as SVG");
  c->callback([&run, a] {
    run = [a] {
      if (a->json && a->csv) throw InputError("--csv", "give --json or --csv, not both");
      ResultsDb db = ResultsDb::open(a->results.empty() ? ResultsDb::defaultPath() : a->results);
      if (!a->expert.empty()) db.setExpert(a->expert, true);
      if (!a->not_expert.empty()) db.setExpert(a->not_expert, false);
      if (!a->plot.empty() && a->trainee.empty()) throw InputError("--plot", "needs --trainee: whose learning curves");
      const std::vector<SessionRow> all = db.sessions();
      const std::vector<std::string> experts = db.experts();
      std::vector<SessionRow> rows;
      for (const SessionRow& r : all)
        if (a->trainee.empty() || r.trainee == a->trainee) rows.push_back(r);
      // Each session against the experts' sessions, the trainee's own left out.
      auto reference = [&](const SessionRow& r) { return referenceFor(all, experts, r.trainee); };
      if (!a->plot.empty()) writeLearningCurvesSvg(a->plot, a->trainee, rows, referenceFor(all, experts, a->trainee));
      if (a->json) {
        nlohmann::json j = {{"results", db.target()}, {"schema_version", db.schemaVersion()}, {"sessions", nlohmann::json::array()}};
        for (const SessionRow& r : rows) j["sessions"].push_back(toJson(r, db.isExpert(r.trainee), reference(r)));
        std::printf("%s\n", j.dump(2).c_str());
      } else if (a->csv) {
        std::printf("id,trainee,expert,started_at,scenario,device,seconds,tumour_removed_fraction,healthy_removed_mm3,"
                    "approach_removed_mm3,score,recording,blood_loss_ml,sources_open\n");
        for (const SessionRow& r : rows)
          std::printf("%lld,%s,%d,%s,%s,%s,%.3f,%.4f,%.1f,%.1f,%.2f,%s,%.3f,%llu\n", (long long)r.id,
                      csvField(r.trainee).c_str(), db.isExpert(r.trainee) ? 1 : 0, r.started_at.c_str(),
                      csvField(r.scenario).c_str(), csvField(r.device).c_str(), r.seconds, r.tumour_removed_fraction,
                      r.healthy_removed_mm3, r.approach_removed_mm3, r.score, csvField(r.recording_path).c_str(),
                      r.blood_loss_ml, (unsigned long long)r.sources_open);
      } else {
        std::printf("%s: %zu sessions\n", db.target().c_str(), rows.size());
        std::printf("%5s  %-20s  %-20s  %7s  %7s  %9s  %8s  %6s  %s\n", "id", "trainee", "started (UTC)", "seconds",
                    "tumour%", "harm mm3", "blood mL", "score", "score vs experts");
        for (const SessionRow& r : rows) {
          const double p = percentileAgainst(sessionMetrics()[2], r.score, sameFormula(r, reference(r)));
          char pct[48] = "-";
          if (p >= 0.0) std::snprintf(pct, sizeof pct, "%.0fth percentile", p);
          if (r.score_formula != SessionRow::kScoreFormula)
            std::snprintf(pct + std::strlen(pct), sizeof pct - std::strlen(pct), " (old formula %d)", r.score_formula);
          std::printf("%5lld  %-20s  %-20s  %7.1f  %7.1f  %9.0f  %8.2f  %6.1f  %s\n", (long long)r.id, r.trainee.c_str(),
                      r.started_at.c_str(), r.seconds, 100.0 * r.tumour_removed_fraction, r.healthy_removed_mm3,
                      r.blood_loss_ml, r.score, pct);
        }
      }
      return kExitOk;
    };
  });
}

}  // namespace microsim::cli
