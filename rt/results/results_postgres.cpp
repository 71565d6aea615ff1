// The PostgreSQL engine (libpqxx): a training centre's server, several stations.
#include <pqxx/pqxx>

#include "rt/results/results_engine.h"
#include "scene/error.h"

namespace microsim {
namespace {

// The same schema as results_sqlite.cpp, version for version, in PostgreSQL's types.
constexpr const char* kMigrations[] = {
    // 1: trainees and their sessions.
    R"sql(
    CREATE TABLE trainees (
      id TEXT PRIMARY KEY,
      expert BOOLEAN NOT NULL DEFAULT FALSE
    );
    CREATE TABLE sessions (
      id BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
      trainee_id TEXT NOT NULL REFERENCES trainees(id),
      started_at TEXT NOT NULL,
      scenario TEXT NOT NULL,
      volume TEXT NOT NULL,
      device TEXT NOT NULL,
      seconds DOUBLE PRECISION NOT NULL,
      tumour_removed_fraction DOUBLE PRECISION NOT NULL,
      tumour_removed_mm3 DOUBLE PRECISION NOT NULL,
      healthy_removed_mm3 DOUBLE PRECISION NOT NULL,
      approach_removed_mm3 DOUBLE PRECISION NOT NULL,
      score DOUBLE PRECISION NOT NULL,
      edits BIGINT NOT NULL,
      edits_lost BIGINT NOT NULL,
      period_error_p99_us DOUBLE PRECISION NOT NULL,
      recording_path TEXT NOT NULL DEFAULT '',
      recording_checksum TEXT NOT NULL DEFAULT ''
    );
    CREATE INDEX sessions_by_trainee ON sessions(trainee_id, id);
    )sql",
    // 2: the session's metrics in NeuroVR's groups (docs/METRICS.md).
    R"sql(
    ALTER TABLE sessions ADD COLUMN quality DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN safety DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN efficiency DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN critical_contacts BIGINT NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN critical_contact_s DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN max_force_n DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN mean_force_n DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN over_limit_s DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN path_length_mm DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN cut_activations BIGINT NOT NULL DEFAULT 0;
    )sql",
    // 3: which composite the score is; the rows already stored were scored by formula 1.
    R"sql(
    ALTER TABLE sessions ADD COLUMN score_formula INTEGER NOT NULL DEFAULT 1;
    )sql",
    // 4: the operating field's metrics (bleeding). Formula 3 adds the blood lost to the
    // harm; the rows stored before bled nothing, so their formula-2 score is their
    // formula-3 score, and they are marked so.
    R"sql(
    ALTER TABLE sessions ADD COLUMN blood_loss_ml DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN mean_control_s DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN tumour_hidden_s DOUBLE PRECISION NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN sources_opened BIGINT NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN sources_open BIGINT NOT NULL DEFAULT 0;
    UPDATE sessions SET score_formula = 3 WHERE score_formula = 2;
    )sql",
};
static_assert(std::size(kMigrations) == size_t(ResultsDb::kSchemaVersion));

// Stations that open the database at once migrate it one at a time.
constexpr int64_t kMigrationLock = 0x6d6963726f73696dLL;  // "microsim"

class PostgresEngine final : public ResultsEngine {
 public:
  PostgresEngine(std::unique_ptr<pqxx::connection> c, std::string url) : c_(std::move(c)), url_(std::move(url)) {
    migrate();
  }

  int schemaVersion() const override {
    pqxx::nontransaction tx(*c_);
    return tx.exec("SELECT COALESCE(MAX(version), 0) FROM schema_migrations")[0][0].as<int>();
  }

  int64_t addSession(const SessionRow& r) override {
    pqxx::work tx(*c_);
    tx.exec_params("INSERT INTO trainees (id) VALUES ($1) ON CONFLICT DO NOTHING", r.trainee);
    const pqxx::result res = tx.exec_params(
        "INSERT INTO sessions (trainee_id, started_at, scenario, volume, device, seconds, tumour_removed_fraction, "
        "tumour_removed_mm3, healthy_removed_mm3, approach_removed_mm3, score, edits, edits_lost, period_error_p99_us, "
        "recording_path, recording_checksum, quality, safety, efficiency, critical_contacts, critical_contact_s, "
        "max_force_n, mean_force_n, over_limit_s, path_length_mm, cut_activations, score_formula, blood_loss_ml, "
        "mean_control_s, tumour_hidden_s, sources_opened, sources_open) VALUES ($1,$2,$3,$4,$5,"
        "$6,$7,$8,$9,$10,$11,$12,$13,$14,$15,$16,$17,$18,$19,$20,$21,$22,$23,$24,$25,$26,$27,$28,$29,$30,$31,$32) RETURNING id",
        r.trainee, r.started_at, r.scenario, r.volume, r.device, r.seconds, r.tumour_removed_fraction,
        r.tumour_removed_mm3, r.healthy_removed_mm3, r.approach_removed_mm3, r.score, int64_t(r.edits),
        int64_t(r.edits_lost), r.period_error_p99_us, r.recording_path, r.recording_checksum, r.quality, r.safety,
        r.efficiency, int64_t(r.critical_contacts), r.critical_contact_s, r.max_force_n, r.mean_force_n, r.over_limit_s,
        r.path_length_mm, int64_t(r.cut_activations), r.score_formula, r.blood_loss_ml, r.mean_control_s, r.tumour_hidden_s,
        int64_t(r.sources_opened), int64_t(r.sources_open));
    const int64_t id = res[0][0].as<int64_t>();
    tx.commit();
    return id;
  }

  void setExpert(const std::string& trainee, bool expert) override {
    pqxx::work tx(*c_);
    tx.exec_params("INSERT INTO trainees (id, expert) VALUES ($1, $2) ON CONFLICT (id) DO UPDATE SET expert = $2", trainee,
                   expert);
    tx.commit();
  }

  bool isExpert(const std::string& trainee) const override {
    pqxx::nontransaction tx(*c_);
    const pqxx::result r = tx.exec_params("SELECT expert FROM trainees WHERE id = $1", trainee);
    return !r.empty() && r[0][0].as<bool>();
  }

  std::vector<std::string> experts() const override {
    pqxx::nontransaction tx(*c_);
    std::vector<std::string> out;
    for (const pqxx::row& r : tx.exec("SELECT id FROM trainees WHERE expert ORDER BY id")) out.push_back(r[0].as<std::string>());
    return out;
  }

  std::vector<SessionRow> sessions(const std::optional<std::string>& trainee) const override {
    pqxx::nontransaction tx(*c_);
    const std::string cols = kSessionColumns;
    const pqxx::result res = trainee ? tx.exec_params("SELECT " + cols + " FROM sessions WHERE trainee_id = $1 ORDER BY id",
                                                      *trainee)
                                     : tx.exec("SELECT " + cols + " FROM sessions ORDER BY id");
    std::vector<SessionRow> out;
    for (const pqxx::row& row : res) {
      SessionRow r;
      r.id = row[0].as<int64_t>();
      r.trainee = row[1].as<std::string>();
      r.started_at = row[2].as<std::string>();
      r.scenario = row[3].as<std::string>();
      r.volume = row[4].as<std::string>();
      r.device = row[5].as<std::string>();
      r.seconds = row[6].as<double>();
      r.tumour_removed_fraction = row[7].as<double>();
      r.tumour_removed_mm3 = row[8].as<double>();
      r.healthy_removed_mm3 = row[9].as<double>();
      r.approach_removed_mm3 = row[10].as<double>();
      r.score = row[11].as<double>();
      r.edits = uint64_t(row[12].as<int64_t>());
      r.edits_lost = uint64_t(row[13].as<int64_t>());
      r.period_error_p99_us = row[14].as<double>();
      r.recording_path = row[15].as<std::string>();
      r.recording_checksum = row[16].as<std::string>();
      r.quality = row[17].as<double>();
      r.safety = row[18].as<double>();
      r.efficiency = row[19].as<double>();
      r.critical_contacts = uint64_t(row[20].as<int64_t>());
      r.critical_contact_s = row[21].as<double>();
      r.max_force_n = row[22].as<double>();
      r.mean_force_n = row[23].as<double>();
      r.over_limit_s = row[24].as<double>();
      r.path_length_mm = row[25].as<double>();
      r.cut_activations = uint64_t(row[26].as<int64_t>());
      r.score_formula = row[27].as<int>();
      r.blood_loss_ml = row[28].as<double>();
      r.mean_control_s = row[29].as<double>();
      r.tumour_hidden_s = row[30].as<double>();
      r.sources_opened = uint64_t(row[31].as<int64_t>());
      r.sources_open = uint64_t(row[32].as<int64_t>());
      out.push_back(std::move(r));
    }
    return out;
  }

 private:
  void migrate() {
    pqxx::work tx(*c_);
    tx.exec_params("SELECT pg_advisory_xact_lock($1)", kMigrationLock);
    tx.exec("CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, applied_at TEXT NOT NULL)");
    const int have = tx.exec("SELECT COALESCE(MAX(version), 0) FROM schema_migrations")[0][0].as<int>();
    if (have > ResultsDb::kSchemaVersion)
      throw InputError(url_, "results schema version " + std::to_string(have) + " is newer than this build's (" +
                                 std::to_string(ResultsDb::kSchemaVersion) + "): use a newer microsim");
    for (int v = have; v < ResultsDb::kSchemaVersion; ++v) {
      tx.exec(kMigrations[v]);
      tx.exec_params(
          "INSERT INTO schema_migrations (version, applied_at) VALUES ($1, to_char(now() AT TIME ZONE 'UTC', "
          "'YYYY-MM-DD\"T\"HH24:MI:SS\"Z\"'))",
          v + 1);
    }
    tx.commit();
  }

  std::unique_ptr<pqxx::connection> c_;
  std::string url_;
};

// An error from the server or the driver, as one DatabaseError naming the database.
template <typename Fn>
auto guarded(const std::string& url, Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const InputError&) {
    throw;
  } catch (const pqxx::broken_connection& e) {
    throw InputError(url, std::string("cannot connect to the results database: ") + e.what());
  } catch (const std::exception& e) {
    throw DatabaseError(url + ": " + e.what());
  }
}

// Every call through the engine goes through guarded().
class GuardedEngine final : public ResultsEngine {
 public:
  GuardedEngine(std::unique_ptr<ResultsEngine> e, std::string url) : e_(std::move(e)), url_(std::move(url)) {}
  int schemaVersion() const override { return guarded(url_, [&] { return e_->schemaVersion(); }); }
  int64_t addSession(const SessionRow& r) override { return guarded(url_, [&] { return e_->addSession(r); }); }
  void setExpert(const std::string& t, bool x) override { guarded(url_, [&] { e_->setExpert(t, x); }); }
  bool isExpert(const std::string& t) const override { return guarded(url_, [&] { return e_->isExpert(t); }); }
  std::vector<std::string> experts() const override { return guarded(url_, [&] { return e_->experts(); }); }
  std::vector<SessionRow> sessions(const std::optional<std::string>& t) const override {
    return guarded(url_, [&] { return e_->sessions(t); });
  }

 private:
  std::unique_ptr<ResultsEngine> e_;
  std::string url_;
};

}  // namespace

std::unique_ptr<ResultsEngine> openPostgres(const std::string& url) {
  return guarded(url, [&]() -> std::unique_ptr<ResultsEngine> {
    auto c = std::make_unique<pqxx::connection>(url);
    return std::make_unique<GuardedEngine>(std::make_unique<PostgresEngine>(std::move(c), url), url);
  });
}

}  // namespace microsim
