// PostgreSQL's leases (issue 20, schema/0007_leases.sql): several servers share one database;
// each has a row in `servers` whose heartbeat it renews every third of the lease, and each
// running match and session names its server. A row whose server's lease has expired (it was
// killed, or lost the database) is marked aborted by whichever server sweeps next: at its open
// and after each of its renewals.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/spdlog.h>

#include "server/store/store_impl.hpp"

namespace pingpong::store {

namespace {

// What a heartbeat's sweep marked: the same line whether its COMMIT was answered or was lost and
// the replay found the rows by their mark.
void log_marked(int n) {
  if (n > 0) {
    spdlog::warn("store: {} match(es) or session(s) of a server whose lease expired marked aborted",
                 n);
  }
}

// The held rows a line names at most (the rest counted).
constexpr std::size_t kHeldListed = 10;

}  // namespace

void Store::Impl::register_server() {
  std::random_device device;
  char id[17];
  std::snprintf(id, sizeof id, "%08x%08x", device(), device());
  server_id_ = id;
  insert_server(*db_);
}

void Store::Impl::insert_server(database::Connection& db) {
  database::Statement st(
      db, "INSERT INTO servers (id, started_at, heartbeat, expires_at) VALUES (?, ?, ?, ?)");
  const std::string t = now();
  st.bind(1, server_id_);
  st.bind(2, t);
  st.bind(3, t);
  st.bind(4, time_after(options_.lease));
  st.exec();
}

// Each lock wait of the sweep's transactions at most a tenth of the lease, at most 1 s: the
// writer, and the heartbeat and writes queued behind it, are held up by a lock another session
// holds only that long a statement, well within the lease. A table's lock above all (an ALTER
// TABLE, a LOCK TABLE, a VACUUM FULL): a row another transaction holds is skipped.
void Store::Impl::bound_lock_waits(database::Connection& db) {
  const auto wait = std::clamp(options_.lease / 10, std::chrono::milliseconds(1),
                               std::chrono::milliseconds(1000));
  database::Statement limit(db, "SELECT pg_catalog.set_config('lock_timeout', ?, true)");
  limit.bind(1, std::to_string(wait.count()));
  limit.step();
}

// The rows `sweep` marked aborted (a sweep whose COMMIT was lost: what it made, if it was made),
// and the matches among them appended to `matches` (when given); none when the look-up cannot be
// made now (a table lock past lock_timeout: a later one looks again). It waits for no row: a
// SELECT takes none, and a lost COMMIT still running shows nothing until it is made.
std::optional<int> Store::Impl::marked_by(database::Connection& db, const std::string& sweep,
                                          std::vector<std::int64_t>* matches) {
  int marked = 0;
  std::vector<std::int64_t> found;
  try {
    database::Transaction tx(db);
    bound_lock_waits(db);
    for (const char* table : {"matches", "training_sessions"}) {
      database::Statement st(
          db, std::string("SELECT id FROM ") + table + " WHERE aborted_by = ? ORDER BY id");
      st.bind(1, sweep);
      while (st.step()) {
        ++marked;
        if (table == std::string_view("matches")) found.push_back(st.column(0).as_int64());
      }
    }
    tx.commit();
  } catch (const database::Error& e) {  // a lost connection is not an Error: the writer's
    spdlog::debug("store: sweep {}'s rows not looked up now: {}", sweep, e.what());
    return std::nullopt;
  }
  if (matches != nullptr) matches->insert(matches->end(), found.begin(), found.end());
  return marked;
}

// The expired leases' rows, in one transaction: a running row is orphaned when no live server
// (its expires_at not passed; a row from before 0008 without one: its heartbeat within this
// server's lease) is its server; then the expired servers are forgotten. PostgreSQL only (open()
// for a URL, the heartbeat and sweep_expired_leases(): a SQLite file has one writer, which aborts
// every running row at its open), so its SQL is PostgreSQL's.
//
// It waits for no other session: the sweep runs on this server's one writer connection, behind
// which its heartbeat and all its writes queue, so a sweep that waited for a row another
// transaction holds (a dying server's lost COMMIT still waiting for a synchronous standby, the
// row lock_match_row takes before a rally, any long transaction) would stop this server too, for
// as long, and let its own lease expire. So the rows are taken FOR NO KEY UPDATE SKIP LOCKED (the
// lock the UPDATE itself takes: one that waits for what the UPDATE would wait for, and not for a
// foreign key check's FOR KEY SHARE), and a row held now is left for a later sweep, which finds
// it again (nothing remembers the rows a sweep left: the next one judges the same rows by the
// same leases). A table that another session locks (an ALTER TABLE, a LOCK TABLE) has no row
// to skip: lock_timeout bounds that wait, and the sweep fails, for the next one to try again.
// Each row is still marked once however many servers sweep at once (RETURNING: what this one
// marked).
int Store::Impl::sweep_expired(database::Connection& db, const std::string& sweep,
                               std::vector<std::int64_t>* matches) {
  const std::string cutoff = time_before(options_.lease);
  const std::string t = now();
  // The alive servers (two placeholders: now, the cutoff). Their ids are the primary key, never
  // NULL, so NOT IN over them is exact; a row without a server is taken by IS NULL, and one whose
  // server's row is gone (forgotten below, even while its rows were held) is orphaned too: no
  // foreign key ties matches to servers, so forgetting a server loses none of its rows.
  constexpr const char* kAlive =
      "SELECT id FROM servers WHERE (expires_at IS NOT NULL AND expires_at >= ?) OR "
      "(expires_at IS NULL AND heartbeat >= ?)";
  auto orphaned = [&](std::string_view table) {  // the ids of its orphaned rows (now, the cutoff)
    return "SELECT id FROM " + std::string(table) +
           " WHERE status = 'running' AND (server_id IS NULL OR server_id NOT IN (" + kAlive + "))";
  };
  if (writer_.replaying_in_doubt()) {
    // Its COMMIT was lost, and may have been made, at once or later (it may still run on the
    // server: waiting for a synchronous standby, a stalled disk; a COMMIT needs no client). Not
    // swept again: the rows found by its mark are then exactly what that COMMIT made, reported
    // now, or by a later sweep's look-up of the mark (look_up_in_doubt: remembered when it was
    // lost) if it is not made yet; a row it did not mark is judged by the next sweep.
    if (matches != nullptr) matches->clear();
    return marked_by(db, sweep, matches).value_or(0);
  }
  int marked = 0;
  std::vector<std::string> held;  // the orphaned rows another transaction holds ("match 12")
  auto run = [&] {
    database::Transaction tx(db);
    bound_lock_waits(db);
    for (const char* table : {"matches", "training_sessions"}) {
      // RETURNING: the rows this server marked. Two sweeping at once mark each row once: a row
      // the other holds is skipped, and one it has marked meanwhile is no longer running when
      // the lock is taken (the row rechecked at its latest version). ARRAY(…): the locking read
      // runs once, before the update, whatever the plan.
      database::Statement st(db, std::string("UPDATE ") + table +
                                     " SET status = 'aborted', finished_at = ?, aborted_by = ? "
                                     "WHERE status = 'running' AND id = ANY (ARRAY(" +
                                     orphaned(table) +
                                     " FOR NO KEY UPDATE SKIP LOCKED)) RETURNING id");
      st.bind(1, t);
      st.bind(2, sweep);
      st.bind(3, t);
      st.bind(4, cutoff);
      while (st.step()) {
        ++marked;
        if (matches != nullptr && table == std::string_view("matches"))
          matches->push_back(st.column(0).as_int64());
      }
      // What is still orphaned after this transaction's own marks was skipped: held by another
      // transaction (another server's sweep marking it now, too: its marks not committed yet).
      database::Statement left(db, orphaned(table) + " ORDER BY id");
      left.bind(1, t);
      left.bind(2, cutoff);
      const char* what = table == std::string_view("matches") ? "match " : "training session ";
      while (left.step()) held.push_back(what + std::to_string(left.column(0).as_int64()));
    }
    // The expired servers by their own columns, which FOR UPDATE checks again on the row's
    // latest version: a renewal committed since this statement's snapshot keeps its row (an
    // IN over the live ones would be judged on the snapshot alone, and forget it).
    database::Statement gone(
        db,
        "DELETE FROM servers WHERE id = ANY (ARRAY(SELECT id FROM servers WHERE NOT ((expires_at "
        "IS NOT NULL AND expires_at >= ?) OR (expires_at IS NULL AND heartbeat >= ?)) FOR UPDATE "
        "SKIP LOCKED))");
    gone.bind(1, t);
    gone.bind(2, cutoff);
    gone.exec();
    tx.commit();
  };
  try {
    run();
  } catch (const database::ConnectionLost& e) {
    // Lost during its COMMIT (in doubt) after it had marked rows: that COMMIT may be made, at
    // once or later, for it may still run on the server (waiting for a synchronous standby, a
    // stalled disk; a COMMIT needs no client), while its replay finds nothing by the mark yet or
    // never runs (the database not back within outage_wait). Remembered, so that the sweeps
    // after it look its mark up until its rows are found (look_up_in_doubt).
    if (e.in_doubt() && marked > 0) remember_in_doubt(sweep, marked);
    throw;
  } catch (const database::Error& e) {
    // A statement's failure (its lock_timeout, above all), its transaction rolled back: nothing
    // of it was made, and the next sweep (a third of a lease later) judges the same rows. Not
    // the heartbeat's failure (renewed before it) nor the open's. A lost connection is not an
    // Error and goes to the writer, which replays the job.
    if (!sweep_failing_) {
      spdlog::warn(
          "store: the sweep of expired leases failed, and is tried again at each heartbeat "
          "(logged once until it works): {}",
          e.what());
    }
    sweep_failing_ = true;
    if (matches != nullptr) matches->clear();
    return 0;
  }
  if (sweep_failing_) spdlog::info("store: the sweep of expired leases works again");
  sweep_failing_ = false;
  // A held row is logged once it has been held at two sweeps in a row (a third of a lease or
  // more: a transaction that does not end, not another server's sweep of the same rows at the
  // same moment, which ends in milliseconds), and not again while it stays held; it is marked,
  // and logged as marked, by the first sweep after its holder ended. sweep_held_ has each row
  // held at the last sweep, and whether it was logged.
  std::map<std::string, bool> now_held;
  std::vector<std::string> newly;
  for (const auto& row : held) {
    const auto before = sweep_held_.find(row);
    if (before == sweep_held_.end()) {
      spdlog::debug("store: {} of a server whose lease expired held by another transaction", row);
      now_held[row] = false;
      continue;
    }
    if (!before->second) newly.push_back(row);
    now_held[row] = true;
  }
  if (!newly.empty()) {
    std::string rows;
    for (std::size_t i = 0; i < newly.size() && i < kHeldListed; ++i)
      rows += (i > 0 ? ", " : "") + newly[i];
    if (newly.size() > kHeldListed)
      rows += " and " + std::to_string(newly.size() - kHeldListed) + " more";
    spdlog::warn(
        "store: {} of a server whose lease expired still held by another transaction (a lost "
        "COMMIT still waiting, for a synchronous standby or a stalled disk, or a long "
        "transaction): left running; the first sweep after that transaction ends marks it aborted",
        rows);
  }
  sweep_held_ = std::move(now_held);
  return marked;
}

// The bound, kSweepInDoubtFor (an hour): PostgreSQL itself ends a COMMIT whose client is gone
// only when it is made (idle_in_transaction_session_timeout does not end a COMMIT in progress, nor
// does a broken client connection): a standby wait lasts until a standby answers or an operator
// changes synchronous_standby_names or ends the session, which takes minutes to hours, so a bound
// of a few leases would give up on most of them. A look-up is two probes of the partial indexes
// on aborted_by (schema/0010_swept_index.sql), and a mark is kept only for a sweep whose
// connection was lost during its COMMIT after it had marked rows; the bound only stops the
// look-ups of a COMMIT that was never made (rolled back, its session ended before it was sent).
void Store::Impl::remember_in_doubt(const std::string& sweep, int rows) {
  for (const auto& kept : sweeps_in_doubt_) {
    if (kept.mark == sweep) return;  // a replay lost again: kept since its first loss
  }
  if (sweeps_in_doubt_.size() >= kSweepsInDoubtKept) {
    const auto& oldest = sweeps_in_doubt_.front();
    spdlog::warn(
        "store: sweep {}, whose COMMIT was lost after it had marked {} row(s), not seen made and "
        "no longer looked for ({} newer ones kept): if it is made, its matches are aborted "
        "without their streams' end (find them by aborted_by = '{}')",
        oldest.mark, oldest.rows, kSweepsInDoubtKept, oldest.mark);
    sweeps_in_doubt_.pop_front();
  }
  sweeps_in_doubt_.push_back({sweep, rows, std::chrono::steady_clock::now()});
}

int Store::Impl::look_up_in_doubt(database::Connection& db, const std::string& own, int own_rows,
                                  std::vector<std::int64_t>* matches) {
  if (sweeps_in_doubt_.empty()) return 0;
  const auto now = std::chrono::steady_clock::now();
  int found = 0;
  std::vector<std::int64_t> ids;
  std::vector<std::string> made;  // forgotten once every look-up has answered
  try {
    for (const auto& kept : sweeps_in_doubt_) {
      if (kept.mark == own) {
        if (own_rows > 0) made.push_back(kept.mark);  // found by this job's replay in doubt
        continue;
      }
      // A COMMIT is made whole: one row found by the mark is all of them, reported once. None
      // when the look-up could not be made now (a table lock): kept, for the next sweep.
      const int n = marked_by(db, kept.mark, &ids).value_or(0);
      if (n == 0) continue;
      spdlog::info(
          "store: sweep {}'s lost COMMIT was made after its replay looked: {} row(s) found by "
          "its mark now, their matches reported",
          kept.mark, n);
      found += n;
      made.push_back(kept.mark);
    }
  } catch (const database::ConnectionLost&) {
    // This job's own sweep was made, but its matches are reported only once the job ends: if it
    // is not replayed (the database not back within outage_wait), a later sweep finds them.
    if (own_rows > 0) remember_in_doubt(own, own_rows);
    throw;
  }
  std::erase_if(sweeps_in_doubt_, [&](const SweepInDoubt& kept) {
    if (std::find(made.begin(), made.end(), kept.mark) != made.end()) return true;
    if (now - kept.since < kSweepInDoubtFor) return false;
    spdlog::warn(
        "store: sweep {}, whose COMMIT was lost after it had marked {} row(s), not seen made "
        "within an hour and no longer looked for: most likely never made (rolled back); if it is "
        "made, its matches are aborted without their streams' end (find them by aborted_by = "
        "'{}')",
        kept.mark, kept.rows, kept.mark);
    return true;
  });
  if (matches != nullptr) matches->insert(matches->end(), ids.begin(), ids.end());
  return found;
}

void Store::Impl::start_heartbeat() {
  heartbeat_ = std::thread([this] {
    const auto every = std::max(options_.lease / 3, std::chrono::milliseconds(1));
    std::unique_lock lock(heartbeat_mutex_);
    bool failing = false;
    while (!heartbeat_wake_.wait_for(lock, every, [this] { return heartbeat_stop_; })) {
      lock.unlock();
      std::vector<std::int64_t> expired;
      const std::string sweep = new_sweep();
      try {
        writer_.call(
            [this, &expired, &sweep](database::Connection& db) {
              expired.clear();  // a replay after a lost connection starts again
              auto& st =
                  writer_.stmt(db, "UPDATE servers SET heartbeat = ?, expires_at = ? WHERE id = ?");
              st.bind(1, now());
              st.bind(2, time_after(options_.lease));
              st.bind(3, server_id_);
              if (st.exec() == 0) {
                // Swept as expired by another server (this one stalled past its lease): back in.
                // Its matches were marked aborted meanwhile: their next rally is fenced
                // (match_writer.cpp), and they end here.
                spdlog::error(
                    "store: this server's lease had expired; registering again (its "
                    "running matches were aborted by another server and end here)");
                insert_server(db);
              }
              if (!options_.sweep) return;
              int own = 0;  // what this job's own sweep marked, or found by its mark in doubt
              // Back from an outage of its own: the others lost the database too and may not
              // have renewed yet, so their leases are judged once a lease has passed.
              if (writer_.reconnected_within(options_.lease)) {
                // This job's own sweep, replayed after its COMMIT was lost (always just after a
                // reconnection, so here): the rows it marked, if that COMMIT was made, are
                // aborted and no later sweep judges them again; their matches are reported now,
                // or, if that COMMIT still runs (nothing found yet), by a later heartbeat's
                // look-up of its mark (remembered when it was lost).
                if (writer_.replaying_in_doubt()) own = marked_by(db, sweep, &expired).value_or(0);
              } else {
                own = sweep_expired(db, sweep, &expired);
              }
              log_marked(own);
              // Not a judgement of leases: made within a lease of a reconnection too.
              log_marked(look_up_in_doubt(db, sweep, own, &expired));
            },
            Replay::kAlways);  // absolute updates, a sweep that marks each row once
        report_expired(std::move(expired));
        if (failing) spdlog::info("store: the heartbeat is renewed again");
        failing = false;
      } catch (const std::exception& e) {
        // Once per outage, not every third of a lease.
        if (!failing)
          spdlog::error("store: {}: the heartbeat failed: {}", file_.string(), e.what());
        failing = true;
      }
      lock.lock();
    }
  });
}

// Under the lock, so that on_leases_expired({}) returns only once no call is in flight (the
// callback must be quick: it queues).
void Store::Impl::report_expired(std::vector<std::int64_t> matches) {
  if (matches.empty()) return;
  std::lock_guard lock(expired_mutex_);
  if (!on_expired_) {
    // Kept for a callback to come (serve registers one just after open), a bounded number.
    for (const auto id : matches) {
      if (expired_at_open_.size() < kExpiredKept) expired_at_open_.push_back(id);
    }
    return;
  }
  try {
    on_expired_(matches);
  } catch (const std::exception& e) {
    spdlog::error("store: after a lease expired: {}", e.what());
  }
}

void Store::Impl::stop_heartbeat() {
  {
    std::lock_guard lock(heartbeat_mutex_);
    heartbeat_stop_ = true;
  }
  heartbeat_wake_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
}

void Store::Impl::fence(std::int64_t match_id) {
  if (!fenced_.insert(match_id).second) return;
  fenced_order_.push_back(match_id);
  if (fenced_order_.size() > kFencedKept) {
    fenced_.erase(fenced_order_.front());
    fenced_order_.pop_front();
  }
}

const std::string& Store::server_id() const { return impl_->server_id_; }

int Store::sweep_expired_leases() {
  if (!impl_->postgres_ || !impl_->options_.sweep) return 0;
  std::vector<std::int64_t> matches;
  const std::string sweep = impl_->new_sweep();
  // The rows it marked (or, replayed in doubt, found by its mark), not those of an earlier sweep
  // whose lost COMMIT was made since, which are reported with them all the same.
  const int n = impl_->writer_.call(
      [&](database::Connection& db) {
        matches.clear();  // a replay after a lost connection starts again
        const int marked = impl_->sweep_expired(db, sweep, &matches);
        impl_->look_up_in_doubt(db, sweep, marked, &matches);
        return marked;
      },
      Replay::kAlways);
  impl_->report_expired(std::move(matches));
  return n;
}

}  // namespace pingpong::store
