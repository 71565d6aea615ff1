#pragma once
// Training results: one row per session, per pseudonymous trainee, in a database that
// migrates itself to the schema this build knows (a table records each migration).
// Two engines hold the same schema:
// - SQLite, the embedded default: one file, nothing to set up; several stations may
//   write one file at once (WAL journal, a busy timeout: no write is lost);
// - PostgreSQL (libpqxx) for a training centre: a postgresql:// URL.
// Values go in as bound parameters, so an id with quotes or SQL in it is stored as given.
// Main thread, setup time: opens files, allocates, blocks on the disk. Throws
// InputError naming the database for a bad target and DatabaseError on failure.
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace microsim {

class DatabaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ResultsEngine;  // results_engine.h

struct SessionRow {
  int64_t id = 0;                 // assigned when stored
  std::string trainee;            // pseudonymous id, as given
  std::string started_at;         // UTC, ISO 8601 ("2026-12-15T09:30:00Z")
  std::string scenario, volume, device;
  double seconds = 0.0;
  double tumour_removed_fraction = 0.0, tumour_removed_mm3 = 0.0;
  double healthy_removed_mm3 = 0.0, approach_removed_mm3 = 0.0;
  double score = 0.0;
  uint64_t edits = 0, edits_lost = 0;
  double period_error_p99_us = 0.0;
  std::string recording_path, recording_checksum;  // empty for a session not recorded
  // Schema 2: the session's metrics (scene/metrics.h, docs/METRICS.md); 0 for older rows.
  double quality = 0.0, safety = 0.0, efficiency = 0.0;
  uint64_t critical_contacts = 0;
  double critical_contact_s = 0.0, max_force_n = 0.0, mean_force_n = 0.0, over_limit_s = 0.0, path_length_mm = 0.0;
  uint64_t cut_activations = 0;
  // Schema 3: which composite `score` is (docs/METRICS.md): 2 weighs the harm against the
  // work done (kScoreFormula); 1, the rows stored before, the weighted mean of the tiers.
  int score_formula = kScoreFormula;
  // Schema 4: the operating field (scene/fluid/, docs/METRICS.md); 0 for older rows.
  // Formula 3 counts the blood lost in the harm; on a session that bled nothing it is
  // formula 2, which the older rows keep.
  double blood_loss_ml = 0.0, mean_control_s = 0.0, tumour_hidden_s = 0.0;
  uint64_t sources_opened = 0, sources_open = 0;
  static constexpr int kScoreFormula = 3;
};

class ResultsDb {
 public:
  static constexpr int kSchemaVersion = 4;

  // target: a postgresql:// (or postgres://) URL, or a SQLite file (its folder is
  // created).
  static ResultsDb open(const std::string& target);
  // The default file: $XDG_DATA_HOME/microsim/results.sqlite, else
  // $HOME/.local/share/microsim/results.sqlite.
  static std::string defaultPath();

  ResultsDb(ResultsDb&&) noexcept;
  ResultsDb& operator=(ResultsDb&&) noexcept;
  ~ResultsDb();

  int schemaVersion() const;
  // Stores the row (the trainee is added if new); returns its id.
  int64_t addSession(const SessionRow& row);
  // Marks a trainee as an expert (a reference for percentiles), adding them if new.
  void setExpert(const std::string& trainee, bool expert);
  bool isExpert(const std::string& trainee) const;
  std::vector<std::string> experts() const;
  // Sessions in the order stored, of one trainee or of all.
  std::vector<SessionRow> sessions(const std::optional<std::string>& trainee = std::nullopt) const;
  const std::string& target() const noexcept { return target_; }

  bool postgres() const noexcept { return postgres_; }

 private:
  ResultsDb(std::unique_ptr<ResultsEngine> e, std::string target, bool postgres);
  std::unique_ptr<ResultsEngine> e_;
  std::string target_;
  bool postgres_ = false;
};

}  // namespace microsim
