// Shared by the store's tests of SQLite files (store_cli_test, store_test's SQLite-only ones): a
// per-test temporary folder, a clock the test sets (store_test_clock.hpp), and raw SQLite access
// to a file. The tests that run on both backends use store_backends.hpp instead.
#pragma once

#include <SQLiteCpp/SQLiteCpp.h>
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "server/store/store.hpp"
#include "tests/server/store/store_test_clock.hpp"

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

inline std::string integrity(const fs::path& file) {
  SQLite::Database db(file.string(), SQLite::OPEN_READONLY);
  return db.execAndGet("PRAGMA integrity_check").getString();
}

inline long long count_rows(const fs::path& file, const std::string& sql) {
  SQLite::Database db(file.string(), SQLite::OPEN_READONLY);
  return db.execAndGet(sql).getInt64();
}

}  // namespace pingpong::store::testing
