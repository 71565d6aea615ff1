// The results database: migrations, rows stored as given, two writers at once.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdio>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <pqxx/pqxx>
#include <set>

#include "rt/results/learning_curves.h"
#include "rt/results/results_db.h"
#include "scene/error.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

SessionRow row(const std::string& trainee, double score) {
  SessionRow r;
  r.trainee = trainee;
  r.started_at = "2026-12-15T09:00:00Z";
  r.scenario = "config/scenarios/craniotomy.json";
  r.volume = "phantom:64";
  r.device = "sim";
  r.seconds = 12.5;
  r.tumour_removed_fraction = 0.5;
  r.score = score;
  r.edits = 1234;
  return r;
}

// Each test runs on both engines: SQLite in a temporary file, and PostgreSQL in a
// fresh database on the server scripts/test.sh starts (MICROSIM_TEST_POSTGRES, a URL
// to its postgres database). Without that server the PostgreSQL runs are skipped,
// unless MICROSIM_REQUIRE_POSTGRES=1 (as the test script sets), when they fail.
class Engines : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() != "postgresql") return;
    const char* base = std::getenv("MICROSIM_TEST_POSTGRES");
    if (!base || !*base) {
      const char* req = std::getenv("MICROSIM_REQUIRE_POSTGRES");
      if (req && std::string(req) == "1") FAIL() << "MICROSIM_TEST_POSTGRES is not set: no server to test against";
      GTEST_SKIP() << "no PostgreSQL server (MICROSIM_TEST_POSTGRES unset)";
    }
    base_ = base;
  }
  void TearDown() override {
    for (const std::string& db : made_) {
      pqxx::connection c(base_);
      pqxx::nontransaction(c).exec("DROP DATABASE IF EXISTS " + db + " WITH (FORCE)");
    }
  }
  // A new, empty results database of this engine.
  std::string freshTarget(const std::string& name) {
    if (GetParam() == "sqlite") return dir_.file(name + ".sqlite");
    static std::atomic<int> n{0};
    const std::string db = "microsim_test_" + std::to_string(getpid()) + "_" + std::to_string(n++);
    pqxx::connection c(base_);
    pqxx::nontransaction(c).exec("CREATE DATABASE " + db);
    made_.push_back(db);
    const size_t at = base_.find("/postgres?");
    return base_.substr(0, at) + "/" + db + base_.substr(at + 9);
  }
  test::TempDir dir_;
  std::string base_;
  std::vector<std::string> made_;
};
INSTANTIATE_TEST_SUITE_P(ResultsDb, Engines, ::testing::Values("sqlite", "postgresql"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST_P(Engines, MigratesOnceAndKeepsRowsAcrossOpens) {
  const std::string path = GetParam() == "sqlite" ? dir_.file("sub/results.sqlite") : freshTarget("m");  // its folder is made
  {
    ResultsDb db = ResultsDb::open(path);
    EXPECT_EQ(db.schemaVersion(), ResultsDb::kSchemaVersion);
    SessionRow first = row("t1", 40);
    first.critical_contacts = 3;
    first.over_limit_s = 1.25;
    first.path_length_mm = 812.5;
    first.safety = 71.0;
    EXPECT_EQ(db.addSession(first), 1);
    EXPECT_EQ(db.addSession(row("t2", 60)), 2);
  }
  ResultsDb again = ResultsDb::open(path);  // a second open migrates nothing
  EXPECT_EQ(again.schemaVersion(), ResultsDb::kSchemaVersion);
  const std::vector<SessionRow> all = again.sessions();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].trainee, "t2");
  EXPECT_DOUBLE_EQ(all[1].score, 60.0);
  EXPECT_EQ(all[0].edits, 1234u);
  EXPECT_EQ(all[0].critical_contacts, 3u);
  EXPECT_EQ(all[0].over_limit_s, 1.25);
  EXPECT_EQ(all[0].path_length_mm, 812.5);
  EXPECT_EQ(all[0].safety, 71.0);
  EXPECT_EQ(again.sessions(std::string("t1")).size(), 1u);
  EXPECT_TRUE(again.sessions(std::string("nobody")).empty());
  again.setExpert("t2", true);
  EXPECT_TRUE(again.isExpert("t2"));
  EXPECT_FALSE(again.isExpert("t1"));
}

TEST_P(Engines, NamesWithQuotesOrSqlAreStoredAsGiven) {
  ResultsDb db = ResultsDb::open(freshTarget("q"));
  const std::string nasty = "o'brien\"; DROP TABLE sessions; --\n\xc3\xa9";
  SessionRow r = row(nasty, 10);
  r.scenario = "it's \"quoted\"";
  db.addSession(r);
  const std::vector<SessionRow> got = db.sessions(nasty);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].trainee, nasty);
  EXPECT_EQ(got[0].scenario, r.scenario);
  EXPECT_EQ(db.sessions().size(), 1u) << "the table is still there";
}

// A station's database as an older microsim left it: `sql` run on a new SQLite file.
::testing::AssertionResult olderDatabase(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) return ::testing::AssertionFailure() << "cannot open " << path;
  const bool ok = sqlite3_exec(db, sql, nullptr, nullptr, nullptr) == SQLITE_OK;
  ::testing::AssertionResult r = ok ? ::testing::AssertionSuccess() : ::testing::AssertionFailure() << sqlite3_errmsg(db);
  sqlite3_close(db);
  return r;
}

// A station's database from before the metrics (schema 1) is migrated in place: its
// rows are kept, with the new metrics at 0 and their score marked as the old formula's,
// and new rows hold them.
TEST(ResultsDbMigration, ASchemaOneDatabaseGainsTheMetricsAndKeepsItsRows) {
  test::TempDir dir;
  const std::string path = dir.file("v1.sqlite");
  const char* v1 = R"sql(
    CREATE TABLE schema_migrations (version INTEGER PRIMARY KEY, applied_at TEXT NOT NULL);
    INSERT INTO schema_migrations VALUES (1, '2026-12-14T10:00:00Z');
    CREATE TABLE trainees (id TEXT PRIMARY KEY, expert INTEGER NOT NULL DEFAULT 0);
    CREATE TABLE sessions (id INTEGER PRIMARY KEY AUTOINCREMENT, trainee_id TEXT NOT NULL REFERENCES trainees(id),
      started_at TEXT NOT NULL, scenario TEXT NOT NULL, volume TEXT NOT NULL, device TEXT NOT NULL, seconds REAL NOT NULL,
      tumour_removed_fraction REAL NOT NULL, tumour_removed_mm3 REAL NOT NULL, healthy_removed_mm3 REAL NOT NULL,
      approach_removed_mm3 REAL NOT NULL, score REAL NOT NULL, edits INTEGER NOT NULL, edits_lost INTEGER NOT NULL,
      period_error_p99_us REAL NOT NULL, recording_path TEXT NOT NULL DEFAULT '', recording_checksum TEXT NOT NULL DEFAULT '');
    CREATE INDEX sessions_by_trainee ON sessions(trainee_id, id);
    INSERT INTO trainees VALUES ('old', 1);
    INSERT INTO sessions (trainee_id, started_at, scenario, volume, device, seconds, tumour_removed_fraction,
      tumour_removed_mm3, healthy_removed_mm3, approach_removed_mm3, score, edits, edits_lost, period_error_p99_us)
      VALUES ('old', '2026-12-14T10:01:00Z', 's.json', 'v', 'sim', 90, 0.5, 100, 20, 300, 33.5, 999, 0, 12);
  )sql";
  ASSERT_TRUE(olderDatabase(path, v1));
  ResultsDb r = ResultsDb::open(path);
  EXPECT_EQ(r.schemaVersion(), 4);
  SessionRow fresh = row("new", 50);
  fresh.max_force_n = 0.75;
  fresh.cut_activations = 4;
  fresh.blood_loss_ml = 2.5;
  fresh.sources_open = 1;
  r.addSession(fresh);
  const std::vector<SessionRow> all = r.sessions();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].trainee, "old");
  EXPECT_EQ(all[0].score, 33.5);
  EXPECT_EQ(all[0].max_force_n, 0.0);
  EXPECT_EQ(all[1].max_force_n, 0.75);
  EXPECT_EQ(all[1].cut_activations, 4u);
  EXPECT_TRUE(r.isExpert("old"));
  // Schema 3: the old row is marked as scored by the old composite, the new one by today's.
  EXPECT_EQ(all[0].score_formula, 1);
  EXPECT_EQ(all[1].score_formula, SessionRow::kScoreFormula);
  EXPECT_EQ(SessionRow::kScoreFormula, 3);
  // Schema 4: the bleeding's figures, 0 for the old row.
  EXPECT_EQ(all[0].blood_loss_ml, 0.0);
  EXPECT_EQ(all[1].blood_loss_ml, 2.5);
  EXPECT_EQ(all[1].sources_open, 1u);
}

// A schema-3 database (formula 2, before bleeding): formula 3 adds blood lost to the
// harm, and its rows bled nothing, so their scores stand and are marked formula 3.
TEST(ResultsDbMigration, FormulaTwoRowsBecomeFormulaThreeWithNoBloodLost) {
  test::TempDir dir;
  const std::string path = dir.file("v3.sqlite");
  const char* v3 = R"sql(
    CREATE TABLE schema_migrations (version INTEGER PRIMARY KEY, applied_at TEXT NOT NULL);
    INSERT INTO schema_migrations VALUES (1, 'a'), (2, 'b'), (3, 'c');
    CREATE TABLE trainees (id TEXT PRIMARY KEY, expert INTEGER NOT NULL DEFAULT 0);
    CREATE TABLE sessions (id INTEGER PRIMARY KEY AUTOINCREMENT, trainee_id TEXT NOT NULL REFERENCES trainees(id),
      started_at TEXT NOT NULL, scenario TEXT NOT NULL, volume TEXT NOT NULL, device TEXT NOT NULL, seconds REAL NOT NULL,
      tumour_removed_fraction REAL NOT NULL, tumour_removed_mm3 REAL NOT NULL, healthy_removed_mm3 REAL NOT NULL,
      approach_removed_mm3 REAL NOT NULL, score REAL NOT NULL, edits INTEGER NOT NULL, edits_lost INTEGER NOT NULL,
      period_error_p99_us REAL NOT NULL, recording_path TEXT NOT NULL DEFAULT '', recording_checksum TEXT NOT NULL DEFAULT '',
      quality REAL NOT NULL DEFAULT 0, safety REAL NOT NULL DEFAULT 0, efficiency REAL NOT NULL DEFAULT 0,
      critical_contacts INTEGER NOT NULL DEFAULT 0, critical_contact_s REAL NOT NULL DEFAULT 0,
      max_force_n REAL NOT NULL DEFAULT 0, mean_force_n REAL NOT NULL DEFAULT 0, over_limit_s REAL NOT NULL DEFAULT 0,
      path_length_mm REAL NOT NULL DEFAULT 0, cut_activations INTEGER NOT NULL DEFAULT 0,
      score_formula INTEGER NOT NULL DEFAULT 1);
    INSERT INTO trainees VALUES ('t', 0);
    INSERT INTO sessions (trainee_id, started_at, scenario, volume, device, seconds, tumour_removed_fraction,
      tumour_removed_mm3, healthy_removed_mm3, approach_removed_mm3, score, edits, edits_lost, period_error_p99_us,
      score_formula) VALUES ('t', 'x', 's.json', 'v', 'sim', 90, 0.5, 100, 20, 300, 17.6, 999, 0, 12, 2),
      ('t', 'y', 's.json', 'v', 'sim', 90, 0.5, 100, 20, 300, 38.2, 999, 0, 12, 1);
  )sql";
  ASSERT_TRUE(olderDatabase(path, v3));
  ResultsDb r = ResultsDb::open(path);
  EXPECT_EQ(r.schemaVersion(), 4);
  const std::vector<SessionRow> all = r.sessions();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].score_formula, 3);
  EXPECT_EQ(all[0].score, 17.6);
  EXPECT_EQ(all[0].blood_loss_ml, 0.0);
  EXPECT_EQ(all[1].score_formula, 1) << "the oldest formula stays marked";
}

TEST(ResultsDbTargets, BadTargetsAreRefusedByName) {
  test::TempDir dir;
  std::ofstream(dir.file("notes.txt")) << "this is not a database, just some text that is long enough to have a header";
  EXPECT_THROW(ResultsDb::open(dir.file("notes.txt")), InputError);
  // No server at that socket: refused by name, not a crash.
  try {
    ResultsDb::open("postgresql:///microsim?host=" + dir.path().string() + "&connect_timeout=2");
    ADD_FAILURE() << "connected to nothing";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ResultsDb::open(""), InputError);
  ResultsDb db = ResultsDb::open(dir.file("r.sqlite"));
  EXPECT_THROW(db.addSession(row("", 1)), InputError) << "a session needs a trainee";
}

TEST_P(Engines, TwoStationsWritingAtOnceLoseNothing) {
  // Both stations open a database nobody has migrated yet: they migrate it once.
  const std::string path = freshTarget("shared");
  constexpr int kEach = 150;
  // Two processes (two stations), each with its own connection, writing at once.
  pid_t kids[2];
  for (int k = 0; k < 2; ++k) {
    kids[k] = fork();
    ASSERT_GE(kids[k], 0);
    if (kids[k] == 0) {
      int rc = 0;
      try {
        ResultsDb db = ResultsDb::open(path);
        for (int i = 0; i < kEach; ++i) db.addSession(row("station" + std::to_string(k), i));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "station %d: %s\n", k, e.what());
        rc = 1;
      }
      _exit(rc);
    }
  }
  for (pid_t p : kids) {
    int status = 0;
    ASSERT_EQ(waitpid(p, &status, 0), p);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  const std::vector<SessionRow> all = ResultsDb::open(path).sessions();
  ASSERT_EQ(all.size(), size_t(2 * kEach));
  std::set<int64_t> ids;
  for (const SessionRow& r : all) ids.insert(r.id);
  EXPECT_EQ(ids.size(), all.size());
  EXPECT_EQ(ResultsDb::open(path).sessions(std::string("station1")).size(), size_t(kEach));
}

TEST(LearningCurves, ASessionIsPlacedAgainstTheExpertsWithoutTheTraineesOwn) {
  std::vector<SessionRow> all;
  for (int i = 0; i < 10; ++i) all.push_back(row("expert-a", 10.0 * i));  // scores 0..90
  all.push_back(row("expert-b", 95));
  all.push_back(row("trainee", 55));
  all.push_back(row("trainee", 99));
  const std::vector<std::string> experts = {"expert-a", "expert-b"};
  const std::vector<SessionRow> ref = referenceFor(all, experts, "trainee");
  EXPECT_EQ(ref.size(), 11u);
  const Metric& score = sessionMetrics().back();
  ASSERT_STREQ(score.name, "score");
  EXPECT_NEAR(percentileAgainst(score, 55, ref), 100.0 * 6 / 11, 1e-9);  // beats 0..50
  EXPECT_DOUBLE_EQ(percentileAgainst(score, 99, ref), 100.0);
  // An expert is placed against the other experts only.
  const std::vector<SessionRow> ref_b = referenceFor(all, experts, "expert-b");
  EXPECT_EQ(ref_b.size(), 10u);
  EXPECT_DOUBLE_EQ(percentileAgainst(score, 95, ref_b), 100.0);
  // Lower is better for healthy tissue removed: against experts who harmed 0, 10, ..
  // 100 mm^3, a session that harmed 35 beats the 7 who harmed more (the direction
  // flipped, it would beat the 4 who harmed less), none harming everyone's least.
  const Metric& harm = sessionMetrics()[1];
  ASSERT_FALSE(harm.higher_is_better);
  std::vector<SessionRow> harmed;
  for (int i = 0; i <= 10; ++i) {
    harmed.push_back(row("expert-a", 50));
    harmed.back().healthy_removed_mm3 = 10.0 * i;
  }
  EXPECT_NEAR(percentileAgainst(harm, 35.0, harmed), 100.0 * 7 / 11, 1e-9);
  EXPECT_DOUBLE_EQ(percentileAgainst(harm, 0.0, harmed), 100.0);
  EXPECT_DOUBLE_EQ(percentileAgainst(harm, 150.0, harmed), 0.0);
  EXPECT_DOUBLE_EQ(percentileAgainst(score, 50, {}), -1.0) << "no reference";
  test::TempDir dir;
  writeLearningCurvesSvg(dir.file("c.svg"), "trainee", {all[11], all[12]}, ref);
  std::ifstream f(dir.file("c.svg"));
  const std::string svg((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("experts' median"), std::string::npos);
  EXPECT_NE(svg.find("score"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

}  // namespace
}  // namespace microsim
