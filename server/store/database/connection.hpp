// The store's database seam (issue 20): a connection, its prepared statements, their columns and
// a transaction, with one implementation per database (sqlite.hpp, and postgres.hpp when built with
// it). The store's SQL is written once against these: `?` placeholders numbered from 1, standard
// SQL that both SQLite and PostgreSQL accept; what differs (opening, migrating, locking) stays with
// the backend. Internal to server/store.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "server/store/errors.hpp"

namespace pingpong::store::database {

// A database's failure (what the backend said, unchanged).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The connection itself was lost (PostgreSQL: the server restarted, the network broke): the
// connection is unusable and a new one is needed. `in_doubt`: it broke while a write may have
// been committed (during COMMIT, or a statement outside BEGIN … COMMIT), so whether it happened
// is unknown; otherwise nothing of the failed transaction was committed (the server rolls back a
// transaction whose connection is gone). A StoreUnavailable, not an Error: a read whose
// connection breaks mid-query may succeed when tried again (REST: 503 with Retry-After), and the
// broken connection is dropped from the pool (broken()); the writer replaces it and replays.
class ConnectionLost : public StoreUnavailable {
 public:
  ConnectionLost(const std::string& what, bool in_doubt)
      : StoreUnavailable(what), in_doubt_(in_doubt) {}
  bool in_doubt() const { return in_doubt_; }

 private:
  bool in_doubt_;
};

// A backend's prepared statement. Bind indexes and column indexes as SQLite's: binds from 1,
// columns from 0. Every failure is an Error.
class StatementImpl {
 public:
  virtual ~StatementImpl() = default;
  virtual void bind_int64(int index, std::int64_t value) = 0;
  virtual void bind_double(int index, double value) = 0;
  virtual void bind_text(int index, const std::string& value) = 0;
  virtual void bind_null(int index) = 0;
  // The next row of the result (the statement runs at the first call); false after the last.
  virtual bool step() = 0;
  // Runs a statement that returns no rows; the number of rows it changed.
  virtual int exec() = 0;
  // Ready to run again; the bindings are kept (clear_bindings drops them).
  virtual void reset() = 0;
  virtual void clear_bindings() = 0;
  virtual bool is_null(int column) const = 0;
  virtual std::int64_t int64_at(int column) const = 0;
  virtual double double_at(int column) const = 0;
  virtual std::string text_at(int column) const = 0;
};

// A column of a statement's current row.
class Column {
 public:
  Column(const StatementImpl* statement, int index) : statement_(statement), index_(index) {}
  bool is_null() const { return statement_->is_null(index_); }
  std::int64_t as_int64() const { return statement_->int64_at(index_); }
  int as_int() const { return static_cast<int>(statement_->int64_at(index_)); }
  double as_double() const { return statement_->double_at(index_); }
  std::string as_text() const { return statement_->text_at(index_); }

 private:
  const StatementImpl* statement_;
  int index_;
};

class Connection;

class Statement {
 public:
  Statement(Connection& connection, const std::string& sql);
  void bind(int index, int value) { impl_->bind_int64(index, value); }
  void bind(int index, std::int64_t value) { impl_->bind_int64(index, value); }
  void bind(int index, double value) { impl_->bind_double(index, value); }
  void bind(int index, const std::string& value) { impl_->bind_text(index, value); }
  void bind(int index, const char* value) { impl_->bind_text(index, value); }
  void bind_null(int index) { impl_->bind_null(index); }
  bool step() { return impl_->step(); }
  int exec() { return impl_->exec(); }
  void reset() { impl_->reset(); }
  void clear_bindings() { impl_->clear_bindings(); }
  Column column(int index) const { return Column(impl_.get(), index); }

 private:
  std::unique_ptr<StatementImpl> impl_;
};

class Connection {
 public:
  virtual ~Connection() = default;
  virtual std::unique_ptr<StatementImpl> prepare(const std::string& sql) = 0;
  // Runs SQL that returns nothing (one statement or several, e.g. a migration).
  virtual void exec(const std::string& sql) = 0;
  // A transaction that writes: SQLite's BEGIN IMMEDIATE (the write lock at once).
  virtual void begin() = 0;
  // A transaction that only reads, one consistent snapshot of the database (SQLite's deferred
  // BEGIN on a read-only connection).
  virtual void begin_snapshot() = 0;
  virtual void commit() = 0;
  virtual void rollback() = 0;
  // Whether the connection is known to be unusable (PostgreSQL's lost connection); a pool drops
  // it then.
  virtual bool broken() const { return false; }
  // Whether it still works as far as can be told without a query: PostgreSQL reads what the
  // server sent an idle connection (a restarting server closes it), without waiting. False when
  // broken(). Before a transaction, so that a lost connection is replaced before anything is sent.
  virtual bool alive() { return !broken(); }
};

inline Statement::Statement(Connection& connection, const std::string& sql)
    : impl_(connection.prepare(sql)) {}

// The first column of the first row of `sql` as an integer (0 for no row).
inline std::int64_t query_int(Connection& connection, const std::string& sql) {
  Statement q(connection, sql);
  return q.step() ? q.column(0).as_int64() : 0;
}

// begin() now (begin_snapshot() for kSnapshot); rollback() at the end of the scope unless
// commit() was called.
class Transaction {
 public:
  enum Kind { kWrite, kSnapshot };
  explicit Transaction(Connection& connection, Kind kind = kWrite) : connection_(connection) {
    if (kind == kSnapshot) {
      connection_.begin_snapshot();
    } else {
      connection_.begin();
    }
  }
  ~Transaction() {
    if (open_) {
      try {
        connection_.rollback();
      } catch (...) {  // a failed rollback leaves the connection to report on its next use
      }
    }
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit() {
    connection_.commit();
    open_ = false;
  }

 private:
  Connection& connection_;
  bool open_ = true;
};

}  // namespace pingpong::store::database
