// Store: opening, health, the queue, and the matches' writes (create, the match writer, status).
#include "server/store/store.hpp"

#include <spdlog/spdlog.h>
#include <cstdio>
#include <iostream>
#include <string_view>

#include "server/store/columns.hpp"
#include "server/store/match_writer.hpp"
#include "server/store/migrations.hpp"
#include "server/store/store_impl.hpp"

namespace pingpong::store {

std::string format_time(std::chrono::system_clock::time_point t) {
  using namespace std::chrono;
  const auto ms = time_point_cast<milliseconds>(t);
  const auto day = floor<days>(ms);
  const year_month_day ymd{day};
  const hh_mm_ss hms{ms - day};
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d-%02u-%02uT%02d:%02d:%02d.%03dZ",
                static_cast<int>(ymd.year()), static_cast<unsigned>(ymd.month()),
                static_cast<unsigned>(ymd.day()), static_cast<int>(hms.hours().count()),
                static_cast<int>(hms.minutes().count()), static_cast<int>(hms.seconds().count()),
                static_cast<int>(hms.subseconds().count()));
  return buf;
}

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Store::~Store() {
  try {
    impl_->writer_.flush();
  } catch (const std::exception& e) {
    spdlog::error("store: {}", e.what());
  }
}

std::unique_ptr<Store> Store::open(const std::filesystem::path& file, StoreOptions options) {
  auto impl = std::make_unique<Impl>(file, std::move(options));
  impl->open();
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

std::unique_ptr<Store> Store::open_target(const std::string& target, StoreOptions options) {
  if (!is_url(target)) return open(std::filesystem::path(target), std::move(options));
  auto impl = std::make_unique<Impl>(target, std::move(options));
  impl->postgres_ = true;
  impl->open();
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

bool Store::is_url(const std::string& target) {
  return target.rfind("postgresql://", 0) == 0 || target.rfind("postgres://", 0) == 0;
}

int Store::schema_version() { return migrations().back().version; }

const std::filesystem::path& Store::path() const { return impl_->file_; }

int Store::aborted_at_open() const { return impl_->aborted_at_open_; }

bool Store::healthy() const {
  if (impl_->postgres_ && !impl_->writer_.connected()) {
    impl_->writer_.probe();  // reconnects on the writer thread; a later call tells
    return false;
  }
  try {
    auto db = impl_->reader();
    return database::query_int(
               *db, impl_->postgres_ ? "SELECT 1" : "SELECT count(*) FROM sqlite_schema") >= 0;
  } catch (const std::exception&) {
    return false;
  }
}

void Store::flush() { impl_->writer_.flush(); }

bool Store::writes_kept() const { return impl_->writer_.kept() > 0; }

std::int64_t Store::create_match(const MatchInfo& info) {
  const std::string at = impl_->now();
  return impl_->insert_running(
      "matches",
      "INSERT INTO matches (status, strategy, params, opponent, "
      "opponent_profile, best_of, seed, pace, preset, started_at, "
      "robot, robot_description, sensing, camera, server_id, id) "
      "VALUES ('running', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING id",
      15, [&info, &at](database::Statement& st) {
        st.bind(1, info.strategy);
        st.bind(2, blob_text(info.params));
        st.bind(3, info.opponent);
        if (info.opponent_profile.is_null()) {
          st.bind_null(4);
        } else {
          st.bind(4, blob_text(info.opponent_profile));
        }
        st.bind(5, info.best_of);
        st.bind(6, static_cast<std::int64_t>(info.seed));
        st.bind(7, info.pace);
        st.bind(8, info.preset);
        st.bind(9, at);
        bind_robot(st, 10, info.robot, info.robot_description);
        bind_sensing(st, 12, info.sensing, info.camera);
        return 14;  // the server's id
      });
}

// PostgreSQL: the id comes from the table's sequence before the INSERT, so that a replay after
// a connection lost during its commit (in doubt) finds whether the row was written: a sequence
// never hands out a number twice, so a row with that id is this insert's own. Found running and
// this server's, it is the new row (its caller carries on); found aborted, a sweep marked it
// while this server was away past its lease, and the start fails; not found, nothing was
// committed and it is inserted. Its replay inserts ON CONFLICT (id) DO NOTHING, then looks the
// row up when nothing was inserted: a lost COMMIT still running on the server is waited for (the
// primary key), then found. A call that fails after such a loss (the database not back within
// outage_wait) posts the row's abort, kept for the database: a row written then is not left
// running under a live server with nobody playing it. SQLite: the id is the file's own.
std::int64_t Store::Impl::insert_running(const char* table, const std::string& sql, int id_index,
                                         const std::function<int(database::Statement&)>& bind) {
  const bool match = std::string_view(table) == "matches";
  const std::string what = match ? "match" : "training session";
  std::int64_t id = 0;  // the sequence's number, once taken (kept by a replay)
  bool doubt = false;   // a connection was lost during the insert's commit
  try {
    return writer_.call(
        [&](database::Connection& db) -> std::int64_t {
          try {
            if (postgres_ && id == 0) {
              auto& next = writer_.stmt(
                  db, std::string("SELECT nextval(pg_get_serial_sequence('") + table + "', 'id'))");
              if (!next.step()) throw StoreError(std::string(table) + ": no id from its sequence");
              id = next.column(0).as_int64();
              next.reset();
            }
            // In doubt, the lost COMMIT may still be running on the server (waiting for a
            // synchronous standby, its session stalled): its row is not visible yet, so a lookup
            // by id would find nothing, and a plain INSERT would wait on the primary key, then
            // fail with a duplicate key once it lands. ON CONFLICT (id) DO NOTHING waits for it
            // the same way, then inserts (rolled back) or inserts nothing (committed); the row
            // is then looked up, as it left it. PostgreSQL only: SQLite's id is taken by the
            // INSERT (id == 0), and nothing earlier still runs.
            const bool replay = id != 0 && writer_.replaying_in_doubt();
            std::string text = sql;
            if (replay) {
              const auto returning = text.rfind(" RETURNING id");
              if (returning == std::string::npos) throw StoreError("no RETURNING id: " + sql);
              text.insert(returning, " ON CONFLICT (id) DO NOTHING");
            }
            auto& st = writer_.stmt(db, text);
            const int server = bind(st);
            if (server_id_.empty()) {
              st.bind_null(server);
            } else {
              st.bind(server, server_id_);
            }
            if (id == 0) {
              st.bind_null(id_index);  // SQLite's rowid
            } else {
              st.bind(id_index, id);
            }
            if (st.step()) {
              const std::int64_t written = st.column(0).as_int64();
              st.reset();
              return written;
            }
            st.reset();
            if (!replay) throw StoreError("the insert returned no id");
            // Its lost COMMIT wrote the row (a sequence's number is never handed out twice).
            auto& row = writer_.stmt(
                db, std::string("SELECT status, server_id FROM ") + table + " WHERE id = ?");
            row.bind(1, id);
            if (!row.step()) throw StoreError(what + " " + std::to_string(id) + ": not found");
            const bool ours = row.column(0).as_text() == "running" && !row.column(1).is_null() &&
                              row.column(1).as_text() == server_id_;
            row.reset();
            if (!ours) {
              doubt = false;  // resolved: aborted already
              throw StoreUnavailable(file_.string() + ": " + what + " " + std::to_string(id) +
                                     " was written, but the connection was lost during its "
                                     "commit and another server marked it aborted meanwhile; "
                                     "it is not started");
            }
            spdlog::info(
                "store: {}: {} {}: the connection was lost during its insert's commit; it was "
                "written, and goes on",
                file_.string(), what, id);
            return id;
          } catch (const database::ConnectionLost& e) {
            if (e.in_doubt() && id != 0) doubt = true;
            throw;
          }
        },
        postgres_ ? Replay::kAlways : Replay::kIfNotCommitted);
  } catch (const std::exception&) {
    if (doubt) {
      spdlog::warn(
          "store: {}: {} {}: the connection was lost during its insert's commit and the "
          "database did not answer again in time; it is not started, and marked aborted once "
          "the database is back if it was written",
          file_.string(), what, id);
      post_status(table, id, "aborted");
    }
    throw;
  }
}

std::unique_ptr<MatchWriter> Store::match_writer(std::int64_t match_id, EventBuffer* events) {
  Attribution initial;
  {
    auto db = impl_->reader();
    database::Statement q(*db, "SELECT strategy, params FROM matches WHERE id = ?");
    q.bind(1, match_id);
    if (q.step()) {
      initial.strategy = q.column(0).as_text();
      initial.params = q.column(1).as_text();
    }
  }
  return std::make_unique<MatchWriter>(impl_.get(), match_id, std::move(initial), events);
}

std::unique_ptr<MatchWriter> Store::match_writer(const MatchRecord& created, EventBuffer* events) {
  Attribution initial;
  initial.strategy = created.strategy;
  initial.params = created.params;
  return std::make_unique<MatchWriter>(impl_.get(), created.id, std::move(initial), events);
}

void Store::mark_match(std::int64_t id, std::string_view status) {
  if (!valid_match_status(status)) {
    throw std::invalid_argument("mark_match: not a match status: " + std::string(status));
  }
  impl_->post_status("matches", id, std::string(status));
}

std::string Store::match_status(std::int64_t id) const {
  auto db = impl_->reader();
  database::Statement q(*db, "SELECT status FROM matches WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) throw NotFound("no match " + std::to_string(id));
  return q.column(0).as_text();
}

int Store::count_matches(std::string_view status) const {
  auto db = impl_->reader();
  database::Statement q(*db, "SELECT count(*) FROM matches WHERE status = ?");
  q.bind(1, std::string(status));
  q.step();
  return q.column(0).as_int();
}

}  // namespace pingpong::store
