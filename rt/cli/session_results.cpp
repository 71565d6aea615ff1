#include "rt/cli/session_results.h"

#include <filesystem>

#include "rt/record/session_file.h"
#include "scene/error.h"

namespace microsim::cli {

void ResultsArgs::add(CLI::App* cmd) {
  cmd->add_option("--trainee", trainee, "pseudonymous trainee id the session is stored under (default anonymous)");
  cmd->add_option("--results", results, "results database: a SQLite file (default " + ResultsDb::defaultPath() + ")");
}

std::string utcNow() { return utcNowIso(); }

ResultsDb openResults(const ResultsArgs& a) {
  if (a.trainee.empty()) throw InputError("--trainee", "empty: give a pseudonymous trainee id");
  return ResultsDb::open(a.results.empty() ? ResultsDb::defaultPath() : a.results);
}

SessionRow storeSession(ResultsDb& db, const ResultsArgs& a, const SimOptions& o, const SimResult& r,
                        const std::string& started_at) {
  SessionRow row;
  row.trainee = a.trainee;
  row.started_at = started_at;
  row.scenario = r.scenario.file;
  row.volume = r.scenario.volume;
  row.device = o.device + (r.probe_name.empty() ? "" : " (" + r.probe_name + ")");
  row.seconds = r.seconds;
  row.tumour_removed_fraction = r.score.tumour_removed_fraction;
  row.tumour_removed_mm3 = r.score.tumour_removed_mm3;
  row.healthy_removed_mm3 = r.score.healthy_removed_mm3;
  row.approach_removed_mm3 = r.score.approach_removed_mm3;
  row.score = r.score.score;
  row.edits = r.edits_sent;
  row.edits_lost = r.edits_lost;
  row.period_error_p99_us = r.haptic.period_error_us.quantile(0.99);
  row.quality = r.metrics.quality;
  row.safety = r.metrics.safety;
  row.efficiency = r.metrics.efficiency;
  row.critical_contacts = r.metrics.critical_contacts;
  row.critical_contact_s = r.metrics.critical_contact_s;
  row.max_force_n = r.metrics.max_force_n;
  row.mean_force_n = r.metrics.mean_force_n;
  row.over_limit_s = r.metrics.over_limit_s;
  row.path_length_mm = r.metrics.path_length_mm;
  row.cut_activations = r.metrics.cut_activations;
  if (r.field) {
    row.blood_loss_ml = r.field_metrics.blood_loss_ml;
    row.mean_control_s = r.field_metrics.mean_control_s;
    row.tumour_hidden_s = r.field_metrics.tumour_hidden_s;
    row.sources_opened = uint64_t(r.field_metrics.sources_opened);
    row.sources_open = uint64_t(r.field_metrics.sources_open);
  }
  if (r.recording) {
    row.recording_path = std::filesystem::absolute(r.recording->path).string();
    row.recording_checksum = r.recording->checksum;
  }
  row.id = db.addSession(row);
  return row;
}

}  // namespace microsim::cli
