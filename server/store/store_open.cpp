// Opening a store: the file's lock, the writer connection, the migrations, the sweep of rows
// a crash left running.
#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string_view>

#include "server/store/database/sqlite.hpp"
#ifdef PINGPONG_HAVE_POSTGRES
#include "server/store/database/postgres.hpp"
#endif
#include "server/store/migrations.hpp"
#include "server/store/store_impl.hpp"

namespace pingpong::store {
namespace {

// pg_advisory_xact_lock's key for pingpong's migrations (any constant; released at COMMIT).
constexpr const char* kMigrationLock = "SELECT pg_advisory_xact_lock(2026122020)";

std::unique_ptr<database::Connection> connect_postgres(const std::string& url) {
#ifdef PINGPONG_HAVE_POSTGRES
  try {
    return database::open_postgres(url);
  } catch (const database::Error& e) {
    throw StoreUnavailable(e.what());  // the server down, the network broken, a bad URL
  }
#else
  throw StoreError(url +
                   ": this pingpong was built without PostgreSQL (install libpqxx-dev and "
                   "build again)");
#endif
}

}  // namespace

Store::Impl::~Impl() {
  stop_heartbeat();
  if (postgres_ && !server_id_.empty()) {
    // A clean stop: this server's row goes (its running rows are already stopped or aborted).
    try {
      writer_.call(
          [this](database::Connection& db) {
            database::Statement st(db, "DELETE FROM servers WHERE id = ?");
            st.bind(1, server_id_);
            st.exec();
          },
          Replay::kAlways);
    } catch (const std::exception&) {  // the lease expires on its own
    }
  }
  writer_.stop();
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
}

// One writing process per file: the `running` → `aborted` sweep at open would otherwise abort
// another process's live matches. An flock on `<file>.lock`, held while the Store lives
// (released by the kernel when the process dies, so a crash leaves no stale lock). A separate
// file, since closing any descriptor of the database itself would drop SQLite's POSIX locks.
void Store::Impl::acquire_file_lock() {
  const std::string lock_path = file_.string() + ".lock";
  lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) {
    throw StoreError(file_.string() + ": cannot open its lock file " + lock_path + ": " +
                     std::strerror(errno));
  }
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char holder[32] = {0};
    const ssize_t n = ::pread(lock_fd_, holder, sizeof holder - 1, 0);
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (err == EWOULDBLOCK) {
      std::string pid = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "";
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      throw StoreError(file_.string() + ": in use by another pingpong process" +
                       (pid.empty() ? "" : " (pid " + pid + ")") +
                       "; one process writes a store at a time (read it with sqlite3, or "
                       "through the server's API)");
    }
    throw StoreError(file_.string() + ": cannot lock " + lock_path + ": " + std::strerror(err));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(lock_fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(lock_fd_, pid.data(), pid.size(), 0);
  }
}

// Opens the writer connection, migrates, marks crashed rows aborted, starts the writer.
void Store::Impl::open() {
  if (postgres_) {
    open_postgres();
    try {
      register_server();
      if (options_.sweep) aborted_at_open_ = sweep_expired(*db_, new_sweep(), &expired_at_open_);
    } catch (const database::ConnectionLost& e) {  // a StoreError, not a database::Error
      // The sweep's COMMIT lost after it had marked rows: no later sweep of this store looks its
      // mark up (it is not opened), so it is said here, for an operator to find them by.
      for (const auto& kept : sweeps_in_doubt_) {
        spdlog::warn(
            "store: the sweep at open, {}, lost its COMMIT after it had marked {} row(s): if it "
            "was made, their matches are aborted without their streams' end (find them by "
            "aborted_by = '{}')",
            kept.mark, kept.rows, kept.mark);
      }
      server_id_.clear();  // the writer never started: ~Impl leaves the row to its lease
      throw StoreUnavailable(file_.string() + ": " + e.what());
    } catch (const database::Error& e) {
      server_id_.clear();
      throw StoreError(file_.string() + ": " + e.what());
    } catch (...) {
      server_id_.clear();
      throw;
    }
    writer_.start(
        db_, [this] { return connect_postgres(file_.string()); }, options_.outage_wait);
    start_heartbeat();
    return;
  }
  const auto where = file_.string();
  acquire_file_lock();
  try {
    db_ = database::open_sqlite(where, database::SqliteMode::kReadWrite, options_.busy_timeout);
  } catch (const database::Error& e) {
    throw StoreError(where + ": cannot open: " + e.what());
  }
  try {
    // The first read of the header tells a database from any other file.
    const int version = static_cast<int>(database::query_int(*db_, "PRAGMA user_version"));
    check_not_newer(version);
    const std::string mode = [this] {
      database::Statement journal(*db_, "PRAGMA journal_mode = WAL");
      return journal.step() ? journal.column(0).as_text() : std::string();
    }();
    if (mode != "wal") throw StoreError(where + ": cannot use WAL (journal_mode " + mode + ")");
    db_->exec("PRAGMA synchronous = NORMAL");  // WAL: durable against a killed process
    db_->exec("PRAGMA foreign_keys = ON");
    migrate();
    database::Transaction tx(*db_);
    database::Statement m(*db_,
                          "UPDATE matches SET status = 'aborted', finished_at = ? "
                          "WHERE status = 'running'");
    const std::string t = now();
    m.bind(1, t);
    aborted_at_open_ = m.exec();
    database::Statement s(*db_,
                          "UPDATE training_sessions SET status = 'aborted', finished_at = ? "
                          "WHERE status = 'running'");
    s.bind(1, t);
    aborted_at_open_ += s.exec();
    tx.commit();
  } catch (const StoreError&) {
    throw;
  } catch (const std::exception& e) {
    throw StoreError(where + ": " + e.what());
  }
  writer_.start(db_);
}

void Store::Impl::check_not_newer(int version) const {
  if (version > schema_version()) {
    throw StoreError(file_.string() + ": schema version " + std::to_string(version) +
                     " is newer than this program's " + std::to_string(schema_version()) +
                     "; use a newer pingpong, or another file");
  }
  if (version < 0) {
    throw StoreError(file_.string() + ": schema version " + std::to_string(version) +
                     " is not one of this program's");
  }
}

// Each migration in its own IMMEDIATE transaction; the version is read inside it, so two
// processes opening the same old file do not both apply it.
void Store::Impl::migrate() {
  for (const Migration& m : migrations()) {
    database::Transaction tx(*db_);
    const int version = static_cast<int>(database::query_int(*db_, "PRAGMA user_version"));
    check_not_newer(version);
    if (version >= m.version) continue;  // the transaction rolls back: nothing was done
    try {
      db_->exec(m.sql);
      db_->exec("PRAGMA user_version = " + std::to_string(m.version));
    } catch (const database::Error& e) {
      throw StoreError(file_.string() + ": migration " + m.name + " failed: " + e.what() +
                       " (rolled back; the file stays at schema version " +
                       std::to_string(version) + ")");
    }
    tx.commit();
  }
}

// SQLite: a new read-only connection (an open is cheap). PostgreSQL: one from the pool of idle
// ones (a new connection is a new server process), given back when the reader is destroyed
// unless it broke; at most kIdleReaders are kept.
Store::Impl::Reader Store::Impl::reader() const {
  if (postgres_) {
    std::unique_ptr<database::Connection> c;
    for (;;) {  // an idle one the server closed meanwhile (a restart) is dropped
      {
        std::lock_guard lock(readers_mutex_);
        if (idle_readers_.empty()) break;
        c = std::move(idle_readers_.back());
        idle_readers_.pop_back();
      }
      if (c->alive()) break;
      c.reset();
    }
    if (!c) c = connect_postgres(file_.string());
    return Reader(c.release(), GiveBack{this});
  }
  try {
    return Reader(database::open_sqlite(file_.string(), database::SqliteMode::kReadOnly,
                                        options_.busy_timeout)
                      .release(),
                  GiveBack{nullptr});
  } catch (const database::Error& e) {
    throw StoreError(file_.string() + ": cannot open for reading: " + e.what());
  }
}

void Store::Impl::GiveBack::operator()(database::Connection* c) const {
  std::unique_ptr<database::Connection> owned(c);
  if (pool == nullptr || owned->broken()) return;
  std::lock_guard lock(pool->readers_mutex_);
  if (pool->idle_readers_.size() < kIdleReaders) pool->idle_readers_.push_back(std::move(owned));
}

// A PostgreSQL database: no file lock (several servers may share it; the leases of
// store_leases.cpp decide what a crash left running). Each migration in its own transaction.
void Store::Impl::open_postgres() {
  const std::string where = file_.string();
  db_ = connect_postgres(where);
  try {
    // Every step under one advisory lock, taken in its transaction: two servers starting on a
    // new database create the version table once and apply each migration once.
    {
      database::Transaction tx(*db_);
      db_->exec(kMigrationLock);
      db_->exec("CREATE TABLE IF NOT EXISTS pingpong_schema_version (version INTEGER NOT NULL)");
      if (database::query_int(*db_, "SELECT count(*) FROM pingpong_schema_version") == 0) {
        db_->exec("INSERT INTO pingpong_schema_version (version) VALUES (0)");
      }
      tx.commit();
    }
    for (const Migration& m : postgres_migrations()) {
      database::Transaction tx(*db_);
      db_->exec(kMigrationLock);
      const int version = static_cast<int>(
          database::query_int(*db_, "SELECT version FROM pingpong_schema_version"));
      check_not_newer(version);
      if (version >= m.version) continue;
      try {
        db_->exec(m.sql);
        db_->exec("UPDATE pingpong_schema_version SET version = " + std::to_string(m.version));
      } catch (const database::ConnectionLost& e) {  // before its COMMIT: nothing of it is made
        throw StoreUnavailable(where + ": migration postgresql/" + m.name + " failed: " + e.what() +
                               " (rolled back; the database stays at schema version " +
                               std::to_string(version) + ")");
      } catch (const database::Error& e) {
        throw StoreError(where + ": migration postgresql/" + m.name + " failed: " + e.what() +
                         " (rolled back; the database stays at schema version " +
                         std::to_string(version) + ")");
      }
      tx.commit();
    }
  } catch (const database::ConnectionLost& e) {
    throw StoreUnavailable(where + ": " + e.what());
  } catch (const StoreError&) {
    throw;
  } catch (const std::exception& e) {
    throw StoreError(where + ": " + e.what());
  }
}

std::string Store::Impl::post_status(const char* table, std::int64_t id, std::string status) {
  // A match's end on PostgreSQL is fenced in the UPDATE (store_leases.cpp): only while it is still
  // running and this server's, not over another server's abort.
  const bool guard = std::string_view(table) == "matches" && status != "running";
  std::string sql = std::string("UPDATE ") + table +
                    " SET status = ?, finished_at = ? WHERE id = ?" + fence_where(guard);
  std::string at = now();
  // Absolute: written again after a lost connection, and kept through an outage.
  writer_.post(
      [this, sql = std::move(sql), table, id, status = std::move(status), at,
       guard](database::Connection& db) {
        if (std::string_view(table) == "matches" && fenced(id)) return;  // not ours any more
        auto& st = writer_.stmt(db, sql);
        st.bind(1, status);
        if (status == "running") {
          st.bind_null(2);
        } else {
          st.bind(2, at);
        }
        st.bind(3, id);
        if (exec_fenced(st, 4, guard)) return;
        // Refused. This write's own commit before a lost connection (a replay in doubt) left the
        // status it writes, on a row still this server's that no sweep marked: the match is
        // still ours, and the end of its stream, kept after this, is written. Anything else is
        // another server's abort: nothing more is written for the match.
        auto& row =
            writer_.stmt(db, "SELECT status, aborted_by, server_id FROM matches WHERE id = ?");
        row.bind(1, id);
        const bool ours = row.step() && row.column(0).as_text() == status &&
                          row.column(1).is_null() && !row.column(2).is_null() &&
                          row.column(2).as_text() == server_id_;
        row.reset();
        if (!ours) fence(id);
      },
      Replay::kDeferred);
  return at;
}

}  // namespace pingpong::store
