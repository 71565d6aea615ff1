#include "rt/results/results_db.h"

#include <cstdlib>
#include <filesystem>

#include "rt/results/results_engine.h"
#include "scene/error.h"

namespace microsim {

ResultsDb::ResultsDb(std::unique_ptr<ResultsEngine> e, std::string target, bool postgres)
    : e_(std::move(e)), target_(std::move(target)), postgres_(postgres) {}
ResultsDb::ResultsDb(ResultsDb&&) noexcept = default;
ResultsDb& ResultsDb::operator=(ResultsDb&&) noexcept = default;
ResultsDb::~ResultsDb() = default;

std::string ResultsDb::defaultPath() {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  const char* home = std::getenv("HOME");
  const std::filesystem::path base = xdg && *xdg ? std::filesystem::path(xdg)
                                     : home && *home ? std::filesystem::path(home) / ".local" / "share"
                                                     : std::filesystem::path(".");
  return (base / "microsim" / "results.sqlite").string();
}

ResultsDb ResultsDb::open(const std::string& target) {
  if (target.empty()) throw InputError("--results", "empty: give a SQLite file or a postgresql:// URL");
  if (target.rfind("postgresql://", 0) == 0 || target.rfind("postgres://", 0) == 0)
    return ResultsDb(openPostgres(target), target, true);
  return ResultsDb(openSqlite(target), target, false);
}

int ResultsDb::schemaVersion() const { return e_->schemaVersion(); }

int64_t ResultsDb::addSession(const SessionRow& row) {
  if (row.trainee.empty()) throw InputError("--trainee", "empty: give a pseudonymous trainee id");
  return e_->addSession(row);
}

void ResultsDb::setExpert(const std::string& trainee, bool expert) { e_->setExpert(trainee, expert); }
bool ResultsDb::isExpert(const std::string& trainee) const { return e_->isExpert(trainee); }
std::vector<std::string> ResultsDb::experts() const { return e_->experts(); }
std::vector<SessionRow> ResultsDb::sessions(const std::optional<std::string>& trainee) const { return e_->sessions(trainee); }

}  // namespace microsim
