// The store's internals shared by its sources: the file, its lock, the writer connection and
// thread, read-only connections, the clock. Opening and migrating are in store_open.cpp, the
// match writer in match_writer.cpp, the queries in store_queries.cpp, the statistics in
// store_stats.cpp, the training sessions in store_training.cpp, the settings in
// store_settings.cpp. Internal to server/store: nothing outside includes it.
#pragma once

#include "server/store/store.hpp"

#include "server/store/database/connection.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "server/store/event_rows.hpp"
#include "server/store/writer_thread.hpp"

namespace pingpong::store {

inline bool valid_match_status(std::string_view s) {
  return s == "running" || s == "finished" || s == "stopped" || s == "aborted";
}

class Store::Impl {
 public:
  Impl(std::filesystem::path file, StoreOptions options)
      : file_(std::move(file)), options_(std::move(options)), writer_(file_.string()) {}
  ~Impl();

  // Locks the file, opens the writer connection, migrates, marks crashed rows aborted, starts
  // the writer thread (store_open.cpp).
  void open();

  std::string now() const {
    return format_time(options_.clock ? options_.clock() : std::chrono::system_clock::now());
  }

  // A connection of its own for a read (SQLite: read-only, WAL, so reads run beside the writer;
  // PostgreSQL: an idle one from a small pool, or a new one; reads in a snapshot). The Reader
  // gives it back when destroyed.
  struct GiveBack {
    const Impl* pool;  // nullptr: close it
    void operator()(database::Connection* c) const;
  };
  using Reader = std::unique_ptr<database::Connection, GiveBack>;
  Reader reader() const;
  static constexpr std::size_t kIdleReaders = 8;

  // The time `ago` before now, in the store's format (lease cutoffs).
  std::string time_before(std::chrono::milliseconds ago) const {
    const auto t = options_.clock ? options_.clock() : std::chrono::system_clock::now();
    return format_time(t - ago);
  }

  std::string time_after(std::chrono::milliseconds later) const {
    const auto t = options_.clock ? options_.clock() : std::chrono::system_clock::now();
    return format_time(t + later);
  }

  // PostgreSQL's leases (store_leases.cpp): this server's row, its renewal, the sweep.
  void register_server();
  void insert_server(database::Connection& db);
  // The rows marked, and the matches among them in `matches` (when given); each marked with
  // `sweep` (aborted_by, schema/0009_swept.sql), one of new_sweep()'s.
  int sweep_expired(database::Connection& db, const std::string& sweep,
                    std::vector<std::int64_t>* matches = nullptr);
  // The rows `sweep` marked (a sweep whose COMMIT was lost: what it made, if made), its matches
  // appended to `matches`; none when it cannot look now (a table lock past lock_timeout). In a
  // transaction of its own, waiting for no row.
  std::optional<int> marked_by(database::Connection& db, const std::string& sweep,
                               std::vector<std::int64_t>* matches);
  // The sweep's lock_timeout, for the open transaction (store_leases.cpp).
  void bound_lock_waits(database::Connection& db);
  // The sweeps whose COMMIT was lost after they had marked rows, looked up again by their marks
  // (marked_by, which waits for nothing) at each later sweep, the matches found appended to
  // `matches`; how many rows were found. `own` is the running job's mark and `own_rows` what its
  // sweep marked (or, replayed in doubt, found by its mark), committed and in `matches` already:
  // not looked up again, and forgotten when found. The last statements of a sweep's job: what
  // it forgets is forgotten only once they all answered, so that a job replayed after a loss
  // among them looks again (and a job that is not replayed leaves its own rows to a later one).
  int look_up_in_doubt(database::Connection& db, const std::string& own, int own_rows,
                       std::vector<std::int64_t>* matches);
  // "<server id>/<n>": a new sweep's mark, taken before its job (a replay keeps it).
  std::string new_sweep() { return server_id_ + "/" + std::to_string(++sweeps_); }
  // Hands `matches` to on_leases_expired's callback (or keeps them for it, at open).
  void report_expired(std::vector<std::int64_t> matches);
  void start_heartbeat();
  void stop_heartbeat();

  // PostgreSQL's fence (store_leases.cpp): a match whose rally found it no longer running as
  // this server's (MatchFenced). Nothing more is written for it. On the writer thread only.
  void fence(std::int64_t match_id);
  bool fenced(std::int64_t match_id) const { return fenced_.count(match_id) > 0; }
  // The fence in SQL: a write of a match or session checks in its own UPDATE that the row is
  // still running and this server's. fence_where() is the tail of its WHERE ("" without leases,
  // SQLite, or when not `on`); exec_fenced() runs it, this server's id bound at `index` when
  // fencing, and answers false when the fence refused it (no row left to update).
  bool fencing() const { return !server_id_.empty(); }
  const char* fence_where(bool on = true) const {
    return on && fencing() ? " AND status = 'running' AND server_id = ?" : "";
  }
  bool exec_fenced(database::Statement& st, int index, bool on = true) const {
    const bool fence = on && fencing();
    if (fence) st.bind(index, server_id_);
    return st.exec() > 0 || !fence;
  }

  // The lock a write takes on its match row before anything else when it must wait for an
  // earlier transaction of that match still running on the server: a COMMIT whose connection was
  // lost while the server went on with it (waiting for a synchronous standby, a stalled disk).
  // Each such transaction holds a lock on the match row until it ends: the UPDATE of the row a
  // rally and a game make, or write_part's FOR SHARE of a player's part, both of which
  // kNoKeyUpdate waits for; a sweeper's part (write_part, by Appender::kSweeper) only the FOR KEY
  // SHARE of its INSERT's foreign key check, which only kUpdate waits for. kNoKeyUpdate lets other
  // servers' inserts that reference the match (a sweeper's part) go on; kUpdate is for the replay
  // of a sweeper's part alone.
  enum class RowLock { kNoKeyUpdate, kUpdate };
  // Defined in match_writer.cpp. The first statement of a replay in doubt (write_rally,
  // write_game, write_part) before it looks its key up, and of a rally's take-out
  // (take_out_rally): it locks the match row in
  // `mode`, with `fenced` only while the row is still running and this server's (fence_where(),
  // the take-out's condition), and answers whether the row was there (fenced, false means another
  // server's sweep aborted the match). Once the earlier transaction ended, the statements after
  // the lock see what it committed (READ COMMITTED: a new snapshot each), and the fence is checked
  // against the row as it left it. Always true on SQLite, with no statement: one writer, nothing
  // earlier still runs.
  bool lock_match_row(database::Connection& db, std::int64_t match_id, bool fenced = false,
                      RowLock mode = RowLock::kNoKeyUpdate);

  // A new running row of `table` (matches or training_sessions) by `sql`, an INSERT … RETURNING
  // id whose placeholders `bind` fills, answering the index of the server's id; the row's id is
  // bound at `id_index`. Synchronous; a connection lost during its commit is resolved by the id
  // (store.cpp). Answers the id.
  std::int64_t insert_running(const char* table, const std::string& sql, int id_index,
                              const std::function<int(database::Statement&)>& bind);
  // Sets the status of row `id` of `table` (matches or training_sessions), finished_at now, or
  // cleared for "running"; answers that `now` (the finished_at written, unless running). The
  // caller has checked the status.
  std::string post_status(const char* table, std::int64_t id, std::string status);

  // A part of a match's event stream (store_events.cpp), in the caller's transaction if any.
  void insert_events(database::Connection& db, std::int64_t match_id, const EventRecord& part);
  // A part in its own transaction, fenced and looked up by its key (append_events), with
  // `notice` (notice_text()'s; "": none) sent in that transaction when the part is written.
  void write_part(database::Connection& db, std::int64_t match_id, const EventRecord& part,
                  Store::Appender by, const std::string& notice);
  // PostgreSQL's notices (store_notices.cpp): a payload of this server's id, `topic` and `body`
  // (std::invalid_argument for a topic with a space or a body over kMaxNoticeBody bytes), and
  // the NOTIFY of several in one statement (delivered at the transaction's end).
  std::string notice_text(const std::string& topic, const std::string& body) const;
  void notify(database::Connection& db, const std::vector<std::string>& payloads);

  std::filesystem::path file_;  // or a PostgreSQL URL
  bool postgres_ = false;       // file_ is a postgresql:// URL (database/postgres.hpp)
  std::string server_id_;       // PostgreSQL: this server's row in `servers`
  StoreOptions options_;
  int aborted_at_open_ = 0;
  std::atomic<std::int64_t> sweeps_{0};  // new_sweep()'s count

  // Store::on_leases_expired's callback, and the matches open() marked before there was one.
  std::mutex expired_mutex_;
  std::function<void(const std::vector<std::int64_t>&)> on_expired_;
  std::vector<std::int64_t> expired_at_open_;
  static constexpr std::size_t kExpiredKept = 4096;

 private:
  void acquire_file_lock();
  void check_not_newer(int version) const;
  void migrate();
  void open_postgres();  // open() for a URL: the connection and the migrations

  std::set<std::int64_t> fenced_;          // the writer thread's
  std::deque<std::int64_t> fenced_order_;  // the same, oldest first (bounds fenced_)
  static constexpr std::size_t kFencedKept = 4096;
  // The sweep's (store_leases.cpp: at open, then on the writer thread only): the rows of expired
  // servers that its last run left because another transaction held them ("match 12"), each with
  // whether it was logged (at the second run in a row that found it held), and whether its last
  // run failed (logged once until one works).
  std::map<std::string, bool> sweep_held_;
  bool sweep_failing_ = false;
  // The sweeps whose COMMIT was lost after they had marked `rows` rows (at `since`), oldest
  // first, and not yet seen made: kept for look_up_in_doubt() for up to kSweepInDoubtFor, at
  // most kSweepsInDoubtKept of them (the oldest given up first). The writer thread's, as the two
  // above (store_leases.cpp says why an hour).
  struct SweepInDoubt {
    std::string mark;
    int rows = 0;
    std::chrono::steady_clock::time_point since;
  };
  std::deque<SweepInDoubt> sweeps_in_doubt_;
  static constexpr std::size_t kSweepsInDoubtKept = 16;
  static constexpr std::chrono::hours kSweepInDoubtFor{1};
  void remember_in_doubt(const std::string& sweep, int rows);
  int lock_fd_ = -1;  // the flock on <file>.lock
  mutable std::mutex readers_mutex_;
  mutable std::vector<std::unique_ptr<database::Connection>> idle_readers_;
  std::thread heartbeat_;
  std::mutex heartbeat_mutex_;
  std::condition_variable heartbeat_wake_;
  bool heartbeat_stop_ = false;

 public:
  // Declared after it: the writer (and its cached statements) go before the connection.
  std::unique_ptr<database::Connection> db_;  // the writer connection: the writer thread's only
  WriterThread writer_;
};

// PostgreSQL (`postgres` true): the open transaction's own idle_in_transaction_session_timeout,
// off until its end (each connection's is database/postgres.hpp's idle_transaction_timeout). For
// the two transactions of the store that idle between their statements: migrate-db's copy, whose
// two sides wait on each other, and the stats' READ ONLY snapshot (store_stats.cpp).
inline void no_idle_timeout(database::Connection& db, bool postgres) {
  if (postgres) db.exec("SET LOCAL idle_in_transaction_session_timeout = 0");
}

}  // namespace pingpong::store
