#include "rt/results/results_engine.h"

#include <sqlite3.h>

#include <chrono>
#include <cstdlib>
#include <thread>
#include <filesystem>

#include "scene/error.h"

namespace microsim {
namespace {

// Each migration takes the schema from version i to i + 1. Append; never edit one
// that has shipped.
constexpr const char* kMigrations[] = {
    // 1: trainees and their sessions.
    R"sql(
    CREATE TABLE trainees (
      id TEXT PRIMARY KEY,
      expert INTEGER NOT NULL DEFAULT 0
    );
    CREATE TABLE sessions (
      id INTEGER PRIMARY KEY AUTOINCREMENT,
      trainee_id TEXT NOT NULL REFERENCES trainees(id),
      started_at TEXT NOT NULL,
      scenario TEXT NOT NULL,
      volume TEXT NOT NULL,
      device TEXT NOT NULL,
      seconds REAL NOT NULL,
      tumour_removed_fraction REAL NOT NULL,
      tumour_removed_mm3 REAL NOT NULL,
      healthy_removed_mm3 REAL NOT NULL,
      approach_removed_mm3 REAL NOT NULL,
      score REAL NOT NULL,
      edits INTEGER NOT NULL,
      edits_lost INTEGER NOT NULL,
      period_error_p99_us REAL NOT NULL,
      recording_path TEXT NOT NULL DEFAULT '',
      recording_checksum TEXT NOT NULL DEFAULT ''
    );
    CREATE INDEX sessions_by_trainee ON sessions(trainee_id, id);
    )sql",
    // 2: the session's metrics in NeuroVR's groups (docs/METRICS.md).
    R"sql(
    ALTER TABLE sessions ADD COLUMN quality REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN safety REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN efficiency REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN critical_contacts INTEGER NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN critical_contact_s REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN max_force_n REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN mean_force_n REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN over_limit_s REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN path_length_mm REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN cut_activations INTEGER NOT NULL DEFAULT 0;
    )sql",
    // 3: which composite the score is; the rows already stored were scored by formula 1.
    R"sql(
    ALTER TABLE sessions ADD COLUMN score_formula INTEGER NOT NULL DEFAULT 1;
    )sql",
    // 4: the operating field's metrics (bleeding). Formula 3 adds the blood lost to the
    // harm; the rows stored before bled nothing, so their formula-2 score is their
    // formula-3 score, and they are marked so.
    R"sql(
    ALTER TABLE sessions ADD COLUMN blood_loss_ml REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN mean_control_s REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN tumour_hidden_s REAL NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN sources_opened INTEGER NOT NULL DEFAULT 0;
    ALTER TABLE sessions ADD COLUMN sources_open INTEGER NOT NULL DEFAULT 0;
    UPDATE sessions SET score_formula = 3 WHERE score_formula = 2;
    )sql",
};
static_assert(std::size(kMigrations) == size_t(ResultsDb::kSchemaVersion));

constexpr int kBusyTimeoutMs = 15000;  // another station's write: wait, do not fail
constexpr int kOpenRetryMs = 10;

constexpr const char* kInsertSession =
    "INSERT INTO sessions (trainee_id, started_at, scenario, volume, device, seconds, tumour_removed_fraction, "
    "tumour_removed_mm3, healthy_removed_mm3, approach_removed_mm3, score, edits, edits_lost, period_error_p99_us, "
    "recording_path, recording_checksum, quality, safety, efficiency, critical_contacts, critical_contact_s, max_force_n, "
    "mean_force_n, over_limit_s, path_length_mm, cut_activations, score_formula, blood_loss_ml, mean_control_s, "
    "tumour_hidden_s, sources_opened, sources_open) VALUES "
    "(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)";

struct Handle {
  sqlite3* db = nullptr;
  ~Handle() {
    if (db) sqlite3_close_v2(db);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw DatabaseError(std::string(sqlite3_db_filename(db, "main") ? sqlite3_db_filename(db, "main") : "results") +
                        ": " + what + ": " + sqlite3_errmsg(db));
  }
  void exec(const char* sql) const {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "unknown error";
      sqlite3_free(err);
      fail(std::string("executing SQL (") + msg + ")");
    }
  }
};

// A prepared statement; finalized on scope exit.
class Stmt {
 public:
  Stmt(const Handle& h, const char* sql) : h_(h) {
    if (sqlite3_prepare_v2(h.db, sql, -1, &s_, nullptr) != SQLITE_OK) h.fail("preparing a statement");
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt& text(int i, const std::string& v) {
    check(sqlite3_bind_text(s_, i, v.data(), int(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Stmt& real(int i, double v) {
    check(sqlite3_bind_double(s_, i, v));
    return *this;
  }
  Stmt& integer(int i, int64_t v) {
    check(sqlite3_bind_int64(s_, i, v));
    return *this;
  }
  bool step() {  // true: a row
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) h_.fail("stepping a statement");
    return false;
  }
  std::string columnText(int i) const {
    const unsigned char* t = sqlite3_column_text(s_, i);
    return t ? std::string(reinterpret_cast<const char*>(t), size_t(sqlite3_column_bytes(s_, i))) : std::string();
  }
  double columnReal(int i) const { return sqlite3_column_double(s_, i); }
  int64_t columnInt(int i) const { return sqlite3_column_int64(s_, i); }

 private:
  void check(int rc) const {
    if (rc != SQLITE_OK) h_.fail("binding a value");
  }
  const Handle& h_;
  sqlite3_stmt* s_ = nullptr;
};

// BEGIN IMMEDIATE ... COMMIT, rolled back if not committed.
class WriteTransaction {
 public:
  explicit WriteTransaction(const Handle& h) : h_(h) { h_.exec("BEGIN IMMEDIATE"); }
  ~WriteTransaction() {
    if (!done_) sqlite3_exec(h_.db, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    h_.exec("COMMIT");
    done_ = true;
  }

 private:
  const Handle& h_;
  bool done_ = false;
};

class SqliteEngine final : public ResultsEngine {
 public:
  SqliteEngine(std::unique_ptr<Handle> h, std::string path) : h_(std::move(h)), path_(std::move(path)) { migrate(); }

  int schemaVersion() const override {
    Stmt s(*h_, "SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
    return s.step() ? int(s.columnInt(0)) : 0;
  }

  int64_t addSession(const SessionRow& r) override {
    WriteTransaction tx(*h_);
    Stmt(*h_, "INSERT OR IGNORE INTO trainees (id) VALUES (?)").text(1, r.trainee).step();
    Stmt s(*h_, kInsertSession);
    s.text(1, r.trainee).text(2, r.started_at).text(3, r.scenario).text(4, r.volume).text(5, r.device);
    s.real(6, r.seconds).real(7, r.tumour_removed_fraction).real(8, r.tumour_removed_mm3);
    s.real(9, r.healthy_removed_mm3).real(10, r.approach_removed_mm3).real(11, r.score);
    s.integer(12, int64_t(r.edits)).integer(13, int64_t(r.edits_lost)).real(14, r.period_error_p99_us);
    s.text(15, r.recording_path).text(16, r.recording_checksum);
    s.real(17, r.quality).real(18, r.safety).real(19, r.efficiency).integer(20, int64_t(r.critical_contacts));
    s.real(21, r.critical_contact_s).real(22, r.max_force_n).real(23, r.mean_force_n).real(24, r.over_limit_s);
    s.real(25, r.path_length_mm).integer(26, int64_t(r.cut_activations)).integer(27, r.score_formula);
    s.real(28, r.blood_loss_ml).real(29, r.mean_control_s).real(30, r.tumour_hidden_s);
    s.integer(31, int64_t(r.sources_opened)).integer(32, int64_t(r.sources_open));
    s.step();
    const int64_t id = sqlite3_last_insert_rowid(h_->db);
    tx.commit();
    return id;
  }

  void setExpert(const std::string& trainee, bool expert) override {
    WriteTransaction tx(*h_);
    Stmt(*h_, "INSERT OR IGNORE INTO trainees (id) VALUES (?)").text(1, trainee).step();
    Stmt(*h_, "UPDATE trainees SET expert = ? WHERE id = ?").integer(1, expert ? 1 : 0).text(2, trainee).step();
    tx.commit();
  }

  bool isExpert(const std::string& trainee) const override {
    Stmt s(*h_, "SELECT expert FROM trainees WHERE id = ?");
    s.text(1, trainee);
    return s.step() && s.columnInt(0) != 0;
  }

  std::vector<std::string> experts() const override {
    Stmt s(*h_, "SELECT id FROM trainees WHERE expert <> 0 ORDER BY id");
    std::vector<std::string> out;
    while (s.step()) out.push_back(s.columnText(0));
    return out;
  }

  std::vector<SessionRow> sessions(const std::optional<std::string>& trainee) const override {
    std::string sql = std::string("SELECT ") + kSessionColumns + " FROM sessions";
    sql += trainee ? " WHERE trainee_id = ? ORDER BY id" : " ORDER BY id";
    Stmt s(*h_, sql.c_str());
    if (trainee) s.text(1, *trainee);
    std::vector<SessionRow> out;
    while (s.step()) {
      SessionRow r;
      r.id = s.columnInt(0);
      r.trainee = s.columnText(1);
      r.started_at = s.columnText(2);
      r.scenario = s.columnText(3);
      r.volume = s.columnText(4);
      r.device = s.columnText(5);
      r.seconds = s.columnReal(6);
      r.tumour_removed_fraction = s.columnReal(7);
      r.tumour_removed_mm3 = s.columnReal(8);
      r.healthy_removed_mm3 = s.columnReal(9);
      r.approach_removed_mm3 = s.columnReal(10);
      r.score = s.columnReal(11);
      r.edits = uint64_t(s.columnInt(12));
      r.edits_lost = uint64_t(s.columnInt(13));
      r.period_error_p99_us = s.columnReal(14);
      r.recording_path = s.columnText(15);
      r.recording_checksum = s.columnText(16);
      r.quality = s.columnReal(17);
      r.safety = s.columnReal(18);
      r.efficiency = s.columnReal(19);
      r.critical_contacts = uint64_t(s.columnInt(20));
      r.critical_contact_s = s.columnReal(21);
      r.max_force_n = s.columnReal(22);
      r.mean_force_n = s.columnReal(23);
      r.over_limit_s = s.columnReal(24);
      r.path_length_mm = s.columnReal(25);
      r.cut_activations = uint64_t(s.columnInt(26));
      r.score_formula = int(s.columnInt(27));
      r.blood_loss_ml = s.columnReal(28);
      r.mean_control_s = s.columnReal(29);
      r.tumour_hidden_s = s.columnReal(30);
      r.sources_opened = uint64_t(s.columnInt(31));
      r.sources_open = uint64_t(s.columnInt(32));
      out.push_back(std::move(r));
    }
    return out;
  }

 private:
  void migrate() {
    WriteTransaction tx(*h_);
    h_->exec("CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, applied_at TEXT NOT NULL)");
    int have = 0;
    {
      Stmt s(*h_, "SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
      if (s.step()) have = int(s.columnInt(0));
    }
    if (have > ResultsDb::kSchemaVersion)
      throw InputError(path_, "results schema version " + std::to_string(have) + " is newer than this build's (" +
                                  std::to_string(ResultsDb::kSchemaVersion) + "): use a newer microsim");
    for (int v = have; v < ResultsDb::kSchemaVersion; ++v) {
      h_->exec(kMigrations[v]);
      Stmt(*h_, "INSERT INTO schema_migrations (version, applied_at) VALUES (?, strftime('%Y-%m-%dT%H:%M:%SZ','now'))")
          .integer(1, v + 1)
          .step();
    }
    tx.commit();
  }

  std::unique_ptr<Handle> h_;
  std::string path_;
};

}  // namespace

std::unique_ptr<ResultsEngine> openSqlite(const std::string& target) {
  const std::filesystem::path p(target);
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  auto h = std::make_unique<Handle>();
  if (sqlite3_open_v2(target.c_str(), &h->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string why = h->db ? sqlite3_errmsg(h->db) : "out of memory";
    throw InputError(target, "cannot open the results database: " + why);
  }
  sqlite3_busy_timeout(h->db, kBusyTimeoutMs);
  // Not a database at all (a text file, a truncated one): say so by name.
  // Switching a new file to WAL while another station creates it can answer "database
  // is locked" without waiting in the busy handler: retry that for the busy timeout.
  char* err = nullptr;
  int rc = SQLITE_OK;
  for (int waited_ms = 0;; waited_ms += kOpenRetryMs) {
    rc = sqlite3_exec(h->db, "PRAGMA journal_mode=WAL; PRAGMA foreign_keys=ON;", nullptr, nullptr, &err);
    if ((rc != SQLITE_BUSY && rc != SQLITE_LOCKED) || waited_ms >= kBusyTimeoutMs) break;
    sqlite3_free(err);
    err = nullptr;
    std::this_thread::sleep_for(std::chrono::milliseconds(kOpenRetryMs));
  }
  if (rc != SQLITE_OK) {
    const std::string why = err ? err : "unknown error";
    sqlite3_free(err);
    throw InputError(target, "not a results database: " + why);
  }
  return std::make_unique<SqliteEngine>(std::move(h), target);
}

}  // namespace microsim
