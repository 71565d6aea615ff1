#pragma once
// What a results engine does for ResultsDb (rt/results/results_db.h): SQLite
// (results_sqlite.cpp) and PostgreSQL (results_postgres.cpp) hold the same schema,
// migrated by the same version numbers. Private to rt/results.
#include <memory>

#include "rt/results/results_db.h"

namespace microsim {

// The sessions table's columns in SessionRow's order, as both engines select them.
inline constexpr const char* kSessionColumns =
    "id, trainee_id, started_at, scenario, volume, device, seconds, tumour_removed_fraction, tumour_removed_mm3, "
    "healthy_removed_mm3, approach_removed_mm3, score, edits, edits_lost, period_error_p99_us, recording_path, "
    "recording_checksum, quality, safety, efficiency, critical_contacts, critical_contact_s, max_force_n, mean_force_n, "
    "over_limit_s, path_length_mm, cut_activations, score_formula, blood_loss_ml, mean_control_s, tumour_hidden_s, "
    "sources_opened, sources_open";

class ResultsEngine {
 public:
  virtual ~ResultsEngine() = default;
  virtual int schemaVersion() const = 0;
  virtual int64_t addSession(const SessionRow& row) = 0;
  virtual void setExpert(const std::string& trainee, bool expert) = 0;
  virtual bool isExpert(const std::string& trainee) const = 0;
  virtual std::vector<std::string> experts() const = 0;
  virtual std::vector<SessionRow> sessions(const std::optional<std::string>& trainee) const = 0;
};

// Open and migrate; throw InputError naming `target` for what is not a results database.
std::unique_ptr<ResultsEngine> openSqlite(const std::string& path);
std::unique_ptr<ResultsEngine> openPostgres(const std::string& url);

}  // namespace microsim
