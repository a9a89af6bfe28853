// Shared by the store's tests: a per-test temporary folder, a clock the test sets, and raw
// SQLite access to a file.
#pragma once

#include <SQLiteCpp/SQLiteCpp.h>
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "server/store/migrations.hpp"
#include "server/store/store.hpp"

namespace pingpong::store::testing {

namespace fs = std::filesystem;

class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "pingpong_store_test.XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path db_path(const std::string& name = "store.db") const { return dir_ / name; }

  fs::path dir_;
};

// A clock the test sets: every time the store asks, it answers `now`.
struct TestClock {
  std::chrono::system_clock::time_point now =
      std::chrono::sys_days{std::chrono::year{2026} / 12 / 1} + std::chrono::hours{9};
  StoreOptions options() {
    StoreOptions o;
    o.clock = [this] { return now; };
    return o;
  }
};

inline int user_version(const fs::path& file) {
  SQLite::Database db(file.string(), SQLite::OPEN_READONLY);
  return db.execAndGet("PRAGMA user_version").getInt();
}

inline std::string integrity(const fs::path& file) {
  SQLite::Database db(file.string(), SQLite::OPEN_READONLY);
  return db.execAndGet("PRAGMA integrity_check").getString();
}

inline long long count_rows(const fs::path& file, const std::string& sql) {
  SQLite::Database db(file.string(), SQLite::OPEN_READONLY);
  return db.execAndGet(sql).getInt64();
}

// Makes `file` a database at the version just before the migration whose name ends with
// `suffix` (e.g. "_attribution.sql"), then runs `rows` (the old rows the test upgrades). The
// migration is found by name, whatever its number after merges; a missing one fails the test.
inline void make_file_before(const fs::path& file, const std::string& suffix,
                             const std::string& rows) {
  const auto& all = migrations();
  std::size_t at = all.size();
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (std::string(all[i].name).find(suffix) != std::string::npos) at = i;
  }
  ASSERT_LT(at, all.size()) << "no schema/NNNN" << suffix;
  SQLite::Database db(file.string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
  for (std::size_t i = 0; i < at; ++i) db.exec(all[i].sql);
  db.exec(rows);
  db.exec("PRAGMA user_version = " + std::to_string(all[at].version - 1));
}

}  // namespace pingpong::store::testing
