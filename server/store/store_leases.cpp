// PostgreSQL's leases (issue 20, schema/0007_leases.sql): several servers share one database;
// each has a row in `servers` whose heartbeat it renews every third of the lease, and each
// running match and session names its server. A row whose server's lease has expired (it was
// killed, or lost the database) is marked aborted by whichever server sweeps next: at its open
// and after each of its renewals.
#include <algorithm>
#include <cstdio>
#include <random>
#include <string_view>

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

// The rows `sweep` marked aborted (a sweep whose COMMIT was lost, replayed in doubt: what it
// made, if it was made), and the matches among them appended to `matches` (when given).
int Store::Impl::marked_by(database::Connection& db, const std::string& sweep,
                           std::vector<std::int64_t>* matches) {
  int marked = 0;
  for (const char* table : {"matches", "training_sessions"}) {
    database::Statement st(
        db, std::string("SELECT id FROM ") + table + " WHERE aborted_by = ? ORDER BY id");
    st.bind(1, sweep);
    while (st.step()) {
      ++marked;
      if (matches != nullptr && table == std::string_view("matches"))
        matches->push_back(st.column(0).as_int64());
    }
  }
  return marked;
}

// The expired leases' rows, in one transaction: a running row is orphaned when no live server
// (its expires_at not passed; a row from before 0008 without one: its heartbeat within this
// server's lease) is its server; then the expired servers are forgotten.
int Store::Impl::sweep_expired(database::Connection& db, const std::string& sweep,
                               std::vector<std::int64_t>* matches) {
  const std::string cutoff = time_before(options_.lease);
  const std::string t = now();
  constexpr const char* kAlive =
      "SELECT id FROM servers WHERE (expires_at IS NOT NULL AND expires_at >= ?) OR "
      "(expires_at IS NULL AND heartbeat >= ?)";
  database::Transaction tx(db);
  int marked = 0;
  auto take = [&](database::Statement& st, std::string_view table) {  // ids, one a row
    while (st.step()) {
      ++marked;
      if (matches != nullptr && table == "matches") matches->push_back(st.column(0).as_int64());
    }
  };
  for (const char* table : {"matches", "training_sessions"}) {
    // RETURNING: the rows this server marked (two sweeping at once mark each row once).
    database::Statement st(db, std::string("UPDATE ") + table +
                                   " SET status = 'aborted', finished_at = ?, aborted_by = ? "
                                   "WHERE status = 'running' AND (server_id IS NULL OR server_id "
                                   "NOT IN (" +
                                   kAlive + ")) RETURNING id");
    st.bind(1, t);
    st.bind(2, sweep);
    st.bind(3, t);
    st.bind(4, cutoff);
    take(st, table);
  }
  if (writer_.replaying_in_doubt()) {
    // Its COMMIT was lost, and may have been made: then the rows marked then are not marked
    // again, and are found by the mark instead (their matches' streams still to be ended).
    if (matches != nullptr) matches->clear();
    marked = marked_by(db, sweep, matches);
  }
  database::Statement gone(db, std::string("DELETE FROM servers WHERE id NOT IN (") + kAlive + ")");
  gone.bind(1, t);
  gone.bind(2, cutoff);
  gone.exec();
  tx.commit();
  return marked;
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
              // Back from an outage of its own: the others lost the database too and may not
              // have renewed yet, so their leases are judged once a lease has passed.
              if (writer_.reconnected_within(options_.lease)) {
                // This job's own sweep, replayed after its COMMIT was lost (always just after a
                // reconnection, so here): the rows it marked, if that COMMIT was made, are
                // aborted and no later sweep finds them; their matches are reported now or never.
                if (writer_.replaying_in_doubt()) log_marked(marked_by(db, sweep, &expired));
                return;
              }
              log_marked(sweep_expired(db, sweep, &expired));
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
  const int n = impl_->writer_.call(
      [&](database::Connection& db) {
        matches.clear();  // a replay after a lost connection starts again
        return impl_->sweep_expired(db, sweep, &matches);
      },
      Replay::kAlways);
  impl_->report_expired(std::move(matches));
  return n;
}

}  // namespace pingpong::store
