#include "server/store/database/sqlite.hpp"

#include <SQLiteCpp/SQLiteCpp.h>

#include <utility>

namespace pingpong::store::database {
namespace {

// Runs `f`, turning SQLiteCpp's exceptions into the seam's Error (the same message).
template <class F>
auto translated(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const SQLite::Exception& e) {
    throw Error(e.what());
  }
}

class SqliteStatement final : public StatementImpl {
 public:
  SqliteStatement(SQLite::Database& db, const std::string& sql)
      : st_(translated([&] { return SQLite::Statement(db, sql); })) {}
  void bind_int64(int index, std::int64_t value) override {
    translated([&] { st_.bind(index, static_cast<int64_t>(value)); });
  }
  void bind_double(int index, double value) override {
    translated([&] { st_.bind(index, value); });
  }
  void bind_text(int index, const std::string& value) override {
    translated([&] { st_.bind(index, value); });
  }
  void bind_null(int index) override {
    translated([&] { st_.bind(index); });
  }
  bool step() override {
    return translated([&] { return st_.executeStep(); });
  }
  int exec() override {
    return translated([&] { return st_.exec(); });
  }
  // sqlite3_reset answers the error of the last step, which step() threw already: a statement
  // whose step failed (a constraint, a trigger's RAISE) is ready again after it, not refused for
  // good (the writer's cached statements are reused by the next job).
  void reset() override { st_.tryReset(); }
  void clear_bindings() override {
    translated([&] { st_.clearBindings(); });
  }
  bool is_null(int column) const override {
    return translated([&] { return st_.isColumnNull(column); });
  }
  std::int64_t int64_at(int column) const override {
    return translated([&] { return static_cast<std::int64_t>(st_.getColumn(column).getInt64()); });
  }
  double double_at(int column) const override {
    return translated([&] { return st_.getColumn(column).getDouble(); });
  }
  std::string text_at(int column) const override {
    return translated([&] { return st_.getColumn(column).getString(); });
  }

 private:
  mutable SQLite::Statement st_;
};

class SqliteConnection final : public Connection {
 public:
  SqliteConnection(const std::string& file, int flags, int busy_ms)
      : db_(translated([&] { return SQLite::Database(file, flags, busy_ms); })) {}
  std::unique_ptr<StatementImpl> prepare(const std::string& sql) override {
    return std::make_unique<SqliteStatement>(db_, sql);
  }
  void exec(const std::string& sql) override {
    translated([&] { db_.exec(sql); });
  }
  void begin() override { exec("BEGIN IMMEDIATE"); }
  void begin_snapshot() override { exec("BEGIN"); }
  void commit() override { exec("COMMIT"); }
  void rollback() override { exec("ROLLBACK"); }

 private:
  SQLite::Database db_;
};

}  // namespace

std::unique_ptr<Connection> open_sqlite(const std::string& file, SqliteMode mode,
                                        std::chrono::milliseconds busy_timeout) {
  const int flags = mode == SqliteMode::kReadOnly
                        ? SQLite::OPEN_READONLY | SQLite::OPEN_FULLMUTEX
                        : SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE | SQLite::OPEN_FULLMUTEX;
  return std::make_unique<SqliteConnection>(file, flags, static_cast<int>(busy_timeout.count()));
}

}  // namespace pingpong::store::database
