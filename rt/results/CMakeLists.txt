# results: every training session's row in a database: SQLite (embedded, the default)
# or PostgreSQL (libpqxx) for a training centre. Setup-time I/O on the main thread;
# nothing here runs on the haptic thread.
add_library(results STATIC
  results_db.cpp
  results_sqlite.cpp
  results_postgres.cpp
  learning_curves.cpp
)
target_include_directories(results PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(results PUBLIC scene microsim_warnings PRIVATE PkgConfig::SQLITE3 PkgConfig::PQXX)
