// Store: opening, health, the queue, and the matches' writes (create, the match writer, status).
#include "server/store/store.hpp"

#include <spdlog/spdlog.h>
#include <cstdio>
#include <iostream>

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
  return impl_->writer_.call([this, &info, &at](database::Connection& db) {
    auto& st = impl_->writer_.stmt(
        db,
        "INSERT INTO matches (status, strategy, params, opponent, "
        "opponent_profile, best_of, seed, pace, preset, started_at, "
        "robot, robot_description, sensing, camera, server_id) "
        "VALUES ('running', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING id");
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
    if (impl_->server_id_.empty()) {
      st.bind_null(14);
    } else {
      st.bind(14, impl_->server_id_);
    }
    if (!st.step()) throw StoreError("the insert returned no id");
    const std::int64_t id = st.column(0).as_int64();
    st.reset();
    return id;
  });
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
