// The store's tests on both backends (issue 20): a test written once against BackendTest runs on
// a SQLite file in a temporary folder and, in a build with the PostgreSQL backend, on a fresh
// database of a throw-away PostgreSQL (tests/support/postgres_server.hpp, one server per test
// process, one database per test). Raw access for a test's checks goes through the store's own
// database seam, so the same SQL reads either.
//
//   class MyTest : public store::testing::BackendTest {};
//   TEST_P(MyTest, Something) { auto s = open(); ... EXPECT_EQ(count("SELECT ..."), 1); }
//   PINGPONG_ON_EVERY_BACKEND(MyTest);
#pragma once

#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/store/database/connection.hpp"
#include "server/store/database/sqlite.hpp"
#include "server/store/migrations.hpp"
#include "server/store/store.hpp"
#ifdef PINGPONG_HAVE_POSTGRES
#include "server/store/database/postgres.hpp"
#include "tests/support/postgres_server.hpp"
#endif

namespace pingpong::store::testing {

enum class Backend { kSqlite, kPostgres };

inline std::vector<Backend> every_backend() {
#ifdef PINGPONG_HAVE_POSTGRES
  return {Backend::kSqlite, Backend::kPostgres};
#else
  return {Backend::kSqlite};
#endif
}

inline std::string backend_name(const ::testing::TestParamInfo<Backend>& info) {
  return info.param == Backend::kSqlite ? "Sqlite" : "Postgres";
}

#ifdef PINGPONG_HAVE_POSTGRES
// The test process's PostgreSQL, started at its first use and stopped at exit.
inline pingpong::testing::PostgresServer& shared_postgres() {
  static pingpong::testing::PostgresServer server;
  return server;
}
#endif

class BackendTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "pingpong_store_test.XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    if (GetParam() == Backend::kSqlite) {
      target_ = (dir_ / "store.db").string();
      return;
    }
#ifdef PINGPONG_HAVE_POSTGRES
    // A build with the backend tests it: no server is a failure (scripts/setup.sh installs
    // postgresql-15 for every build that runs tests), not a skip.
    auto& server = shared_postgres();
    ASSERT_TRUE(server.available()) << server.why_not();
    static std::atomic<int> n{0};
    const std::string name = "t" + std::to_string(++n);
    database::open_postgres(server.url())->exec("CREATE DATABASE " + name);
    target_ = server.url(name);
#endif
  }
  void TearDown() override {
    std::error_code ignored;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ignored);
  }

  bool postgres() const { return GetParam() == Backend::kPostgres; }
  // What `--db` would be: the SQLite file's path or the PostgreSQL URL.
  const std::string& target() const { return target_; }
  std::unique_ptr<Store> open(StoreOptions options = {}) const {
    return Store::open_target(target_, std::move(options));
  }
  // A connection of the test's own to the same database.
  std::unique_ptr<database::Connection> connect() const {
#ifdef PINGPONG_HAVE_POSTGRES
    if (postgres()) return database::open_postgres(target_);
#endif
    return database::open_sqlite(target_, database::SqliteMode::kReadWrite,
                                 std::chrono::milliseconds(2000));
  }
  long long count(const std::string& sql) const { return database::query_int(*connect(), sql); }
  void exec(const std::string& sql) const { connect()->exec(sql); }
  // The database's schema version (SQLite's user_version, PostgreSQL's version table).
  int version() const {
    return static_cast<int>(count(postgres() ? "SELECT version FROM pingpong_schema_version"
                                             : "PRAGMA user_version"));
  }
  // Makes the database one at the version just before the migration whose name ends with
  // `suffix`, in its dialect, then runs `rows` (the old rows the test upgrades; SQL both
  // dialects read). A missing migration fails the test.
  void make_before(const std::string& suffix, const std::string& rows) const {
    const auto& all = postgres() ? postgres_migrations() : migrations();
    std::size_t at = all.size();
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (std::string(all[i].name).find(suffix) != std::string::npos) at = i;
    }
    ASSERT_LT(at, all.size()) << "no schema/NNNN" << suffix;
    auto db = connect();
    for (std::size_t i = 0; i < at; ++i) db->exec(all[i].sql);
    db->exec(rows);
    set_version(*db, all[at].version - 1);
  }
  void set_version(database::Connection& db, int v) const {
    if (postgres()) {
      db.exec("CREATE TABLE IF NOT EXISTS pingpong_schema_version (version INTEGER NOT NULL)");
      db.exec("DELETE FROM pingpong_schema_version");
      db.exec("INSERT INTO pingpong_schema_version (version) VALUES (" + std::to_string(v) + ")");
    } else {
      db.exec("PRAGMA user_version = " + std::to_string(v));
    }
  }
  // A file next to the database, for tests that write other files.
  std::filesystem::path temp_path(const std::string& name) const { return dir_ / name; }

 private:
  std::filesystem::path dir_;
  std::string target_;
};

}  // namespace pingpong::store::testing

#define PINGPONG_ON_EVERY_BACKEND(Suite)                                                 \
  INSTANTIATE_TEST_SUITE_P(Backends, Suite,                                              \
                           ::testing::ValuesIn(::pingpong::store::testing::every_backend()), \
                           ::pingpong::store::testing::backend_name)
