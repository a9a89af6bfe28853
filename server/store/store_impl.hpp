// The store's internals, shared by its sources (store.cpp: opening, the writer thread and the
// matches; store_training.cpp: training sessions, strategy configurations and objectives;
// store_stats.cpp: the statistics). Internal to server/store: nothing outside includes it.
#pragma once

#include "server/store/store.hpp"

#include <SQLiteCpp/SQLiteCpp.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <condition_variable>
#include <deque>
#include <future>
#include <iostream>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <vector>

#include "server/api/errors.hpp"
#include "server/api/match_api.hpp"
#include "server/api/plan_api.hpp"
#include "server/store/migrations.hpp"
#include "server/store/eyes_rows.hpp"
#include "server/store/robot_rows.hpp"
#include "server/store/store_json.hpp"

namespace pingpong::store {

using api::json;

// ---- small helpers ----

inline bool valid_match_status(std::string_view s) {
  return s == "running" || s == "finished" || s == "stopped" || s == "aborted";
}

inline std::string hex_encode(std::string_view text) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(text.size() * 2);
  for (unsigned char c : text) {
    out.push_back(digits[c >> 4]);
    out.push_back(digits[c & 15]);
  }
  return out;
}

inline bool hex_decode(std::string_view hex, std::string* out) {
  if (hex.size() % 2 != 0) return false;
  auto value = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  };
  out->clear();
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    const int hi = value(hex[i]), lo = value(hex[i + 1]);
    if (hi < 0 || lo < 0) return false;
    out->push_back(static_cast<char>(hi * 16 + lo));
  }
  return true;
}

inline bool parse_int64(std::string_view s, std::int64_t* out) {
  if (s.empty() || s.size() > 19) return false;
  std::int64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  *out = v;
  return true;
}

// Keyset tokens: hex of "<kind>|<started_at>|<id>" (newest-first lists) or "<kind>|<index>".
inline std::string time_token(char kind, const std::string& started_at, std::int64_t id) {
  return hex_encode(std::string(1, kind) + "|" + started_at + "|" + std::to_string(id));
}

inline void decode_time_token(char kind, const std::string& token, std::string* started_at,
                       std::int64_t* id) {
  std::string text;
  const auto bad = [&] {
    return api::FieldError("page_token", "is not a page token of this list (use the previous "
                                         "answer's next_page_token)");
  };
  if (!hex_decode(token, &text) || text.size() < 4 || text[0] != kind || text[1] != '|') {
    throw bad();
  }
  const auto bar = text.rfind('|');
  if (bar <= 1) throw bad();
  *started_at = text.substr(2, bar - 2);
  if (started_at->size() != 24 || !parse_int64(text.substr(bar + 1), id)) throw bad();
}

inline std::string index_token(char kind, std::int64_t index) {
  return hex_encode(std::string(1, kind) + "|" + std::to_string(index));
}

inline std::int64_t decode_index_token(char kind, const std::string& token) {
  std::string text;
  std::int64_t index = 0;
  if (!hex_decode(token, &text) || text.size() < 3 || text[0] != kind || text[1] != '|' ||
      !parse_int64(text.substr(2), &index)) {
    throw api::FieldError("page_token", "is not a page token of this list (use the previous "
                                        "answer's next_page_token)");
  }
  return index;
}

inline void check_page_size(int page_size) {
  if (page_size < 1 || page_size > 200) {
    throw api::FieldError("page_size", "must be 1–200, got " + std::to_string(page_size));
  }
}

inline json parse_stored(const std::string& text) {
  return json::parse(text);  // written by us: a failure is a corrupt row, an internal error
}

inline json column_json(const SQLite::Column& c) {
  return c.isNull() ? json(nullptr) : parse_stored(c.getString());
}

inline json opt_double(const SQLite::Column& c) {
  return c.isNull() ? json(nullptr) : json(c.getDouble());
}

inline json opt_bool(const SQLite::Column& c) {
  return c.isNull() ? json(nullptr) : json(c.getInt() != 0);
}

inline json opt_string(const SQLite::Column& c) {
  return c.isNull() ? json(nullptr) : json(c.getString());
}

inline json xy(const SQLite::Column& x, const SQLite::Column& y) {
  if (x.isNull() || y.isNull()) return nullptr;
  return json::array({x.getDouble(), y.getDouble()});
}

inline void bind_opt(SQLite::Statement& st, int index, const std::optional<double>& v) {
  if (v && std::isfinite(*v)) {
    st.bind(index, *v);
  } else {
    st.bind(index);
  }
}

// ---- rows the match writer collects in memory during a rally ----

struct StrikeRow {
  int index = 0;         // the robot's planned strikes before it in the rally (serve included)
  int engine_index = 0;  // StrikePlanInfo::strike_in_rally (the serve included, as `index`)
  bool serve = false;
  std::string observed, truth;  // BallState JSON
  double lead_time = 0.0;
  double target_x = 0.0, target_y = 0.0;
  std::string objectives;
  bool feasible = false;
  std::string reason;
  double t = 0.0, vx = 0.0, vy = 0.0, vz = 0.0, yaw = 0.0, pitch = 0.0;
  std::optional<double> predicted_x, predicted_y, predicted_error;
  std::optional<double> world_x, world_y, error;
  std::optional<double> cost;
  long evaluations = 0;
  double plan_time = 0.0;
  bool replanned = false;
  int frames = 0, plans = 1;
  std::optional<match::EstimateError> estimate_error;
  bool executed = false;
  std::optional<bool> hit;
  std::string miss;
  std::optional<bool> on_opponent_half;
};

struct RallyRow {
  int index = 0;
  int game = 0;
  std::string server, winner, reason, detail;
  int score_robot = 0, score_opponent = 0;
  std::vector<StrikeRow> strikes;
  // this rally's contribution to the match's running totals
  int executed = 0, returns_on_table = 0, landed = 0;
  double landing_error_sum = 0.0;
  int robot_points = 0, opponent_points = 0;
  std::optional<EventRecord> events;  // the rally's envelopes (store_events.cpp), if given
};

using Job = std::function<void(SQLite::Database&)>;

// ---- the implementation ----

class Store::Impl {
 public:
  Impl(std::filesystem::path file, StoreOptions options)
      : file_(std::move(file)), options_(std::move(options)) {}

  ~Impl() {
    stop();
    if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
  }

  // One writing process per file: the `running` → `aborted` sweep at open would otherwise abort
  // another process's live matches. An flock on `<file>.lock`, held while the Store lives
  // (released by the kernel when the process dies, so a crash leaves no stale lock). A separate
  // file, since closing any descriptor of the database itself would drop SQLite's POSIX locks.
  void acquire_file_lock() {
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

  std::string now() const {
    return format_time(options_.clock ? options_.clock() : std::chrono::system_clock::now());
  }

  // Opens the writer connection, migrates, marks crashed rows aborted, starts the writer.
  void open() {
    const auto where = file_.string();
    acquire_file_lock();
    try {
      db_ = std::make_unique<SQLite::Database>(
          where, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE | SQLite::OPEN_FULLMUTEX,
          static_cast<int>(options_.busy_timeout.count()));
    } catch (const SQLite::Exception& e) {
      throw StoreError(where + ": cannot open: " + e.what());
    }
    try {
      // The first read of the header tells a database from any other file.
      const int version = db_->execAndGet("PRAGMA user_version").getInt();
      check_not_newer(version);
      const std::string mode = db_->execAndGet("PRAGMA journal_mode = WAL").getString();
      if (mode != "wal") throw StoreError(where + ": cannot use WAL (journal_mode " + mode + ")");
      db_->exec("PRAGMA synchronous = NORMAL");  // WAL: durable against a killed process
      db_->exec("PRAGMA foreign_keys = ON");
      migrate();
      SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
      SQLite::Statement m(*db_,
                          "UPDATE matches SET status = 'aborted', finished_at = ? "
                          "WHERE status = 'running'");
      const std::string t = now();
      m.bind(1, t);
      aborted_at_open_ = m.exec();
      SQLite::Statement s(*db_,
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
    thread_ = std::thread([this] { run(); });
  }

  void check_not_newer(int version) const {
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
  void migrate() {
    for (const Migration& m : migrations()) {
      SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
      const int version = db_->execAndGet("PRAGMA user_version").getInt();
      check_not_newer(version);
      if (version >= m.version) continue;  // the transaction rolls back: nothing was done
      try {
        db_->exec(m.sql);
        db_->exec("PRAGMA user_version = " + std::to_string(m.version));
      } catch (const SQLite::Exception& e) {
        throw StoreError(file_.string() + ": migration " + m.name + " failed: " + e.what() +
                         " (rolled back; the file stays at schema version " +
                         std::to_string(version) + ")");
      }
      tx.commit();
    }
  }

  // ---- the writer thread ----

  void run() {
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      if (jobs_.empty()) break;  // stopping, queue drained
      Job job = std::move(jobs_.front());
      jobs_.pop_front();
      ++running_;
      lock.unlock();
      try {
        job(*db_);
      } catch (const std::exception& e) {
        std::cerr << "store: " << file_.string() << ": a write failed: " << e.what() << "\n";
        lock.lock();
        if (error_.empty()) error_ = e.what();
        lock.unlock();
      }
      lock.lock();
      --running_;
      if (jobs_.empty() && running_ == 0) idle_.notify_all();
    }
  }

  void post(Job job) {
    {
      std::lock_guard lock(mutex_);
      jobs_.push_back(std::move(job));
    }
    wake_.notify_one();
  }

  // Sets the status of row `id` of `table` (matches or training_sessions), finished_at now, or
  // cleared for "running". The caller has checked the status.
  void post_status(const char* table, std::int64_t id, std::string status) {
    std::string sql = std::string("UPDATE ") + table +
                      " SET status = ?, finished_at = ? WHERE id = ?";
    post([this, sql = std::move(sql), id, status = std::move(status),
          at = now()](SQLite::Database& db) {
      auto& st = stmt(db, sql);
      st.bind(1, status);
      if (status == "running") {
        st.bind(2);
      } else {
        st.bind(2, at);
      }
      st.bind(3, id);
      st.exec();
    });
  }

  // Runs `f` on the writer thread and waits for its result (exceptions are rethrown here).
  template <class F>
  auto call(F f) -> decltype(f(std::declval<SQLite::Database&>())) {
    using R = decltype(f(std::declval<SQLite::Database&>()));
    auto task = std::make_shared<std::packaged_task<R(SQLite::Database&)>>(std::move(f));
    auto result = task->get_future();
    post([task](SQLite::Database& db) { (*task)(db); });
    return result.get();
  }

  void flush() {
    std::unique_lock lock(mutex_);
    idle_.wait(lock, [&] { return jobs_.empty() && running_ == 0; });
    if (!error_.empty()) {
      const std::string e = std::move(error_);
      error_.clear();
      throw StoreError(file_.string() + ": a write failed: " + e);
    }
  }

  void stop() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  // A prepared statement of the writer connection, cached; reset and unbound.
  SQLite::Statement& stmt(SQLite::Database& db, const std::string& sql) {
    auto& slot = statements_[sql];
    if (!slot) slot = std::make_unique<SQLite::Statement>(db, sql);
    slot->reset();
    slot->clearBindings();
    return *slot;
  }

  // A read-only connection of its own (WAL: reads run beside the writer).
  std::unique_ptr<SQLite::Database> reader() const {
    try {
      auto db = std::make_unique<SQLite::Database>(
          file_.string(), SQLite::OPEN_READONLY | SQLite::OPEN_FULLMUTEX,
          static_cast<int>(options_.busy_timeout.count()));
      return db;
    } catch (const SQLite::Exception& e) {
      throw StoreError(file_.string() + ": cannot open for reading: " + e.what());
    }
  }

  // ---- the match writer's jobs ----

  void write_rally(SQLite::Database& db, std::int64_t match_id, const RallyRow& r) {
    SQLite::Transaction tx(db, SQLite::TransactionBehavior::IMMEDIATE);
    auto& ins = stmt(db,
                     "INSERT INTO rallies (match_id, idx, game, server, winner, reason, detail, "
                     "score_robot, score_opponent) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    ins.bind(1, match_id);
    ins.bind(2, r.index);
    ins.bind(3, r.game);
    ins.bind(4, r.server);
    ins.bind(5, r.winner);
    ins.bind(6, r.reason);
    ins.bind(7, r.detail);
    ins.bind(8, r.score_robot);
    ins.bind(9, r.score_opponent);
    ins.exec();
    const std::int64_t rally_id = db.getLastInsertRowid();
    auto& s = stmt(db,
                   "INSERT INTO strikes (rally_id, idx, serve, observed, truth, lead_time, "
                   "target_x, target_y, objectives, feasible, reason, t, vx, vy, vz, "
                   "predicted_x, predicted_y, predicted_error, world_x, world_y, error, cost, "
                   "evaluations, plan_time, replanned, executed, hit, miss, on_opponent_half, "
                   "yaw, pitch, frames, plans, position_error, velocity_error, spin_error) "
                   "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                   "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const StrikeRow& k : r.strikes) {
      s.reset();
      s.clearBindings();
      s.bind(1, rally_id);
      s.bind(2, k.index);
      s.bind(3, k.serve ? 1 : 0);
      s.bind(4, k.observed);
      s.bind(5, k.truth);
      s.bind(6, k.lead_time);
      s.bind(7, k.target_x);
      s.bind(8, k.target_y);
      s.bind(9, k.objectives);
      s.bind(10, k.feasible ? 1 : 0);
      if (k.reason.empty()) {
        s.bind(11);
      } else {
        s.bind(11, k.reason);
      }
      s.bind(12, k.t);
      s.bind(13, k.vx);
      s.bind(14, k.vy);
      s.bind(15, k.vz);
      bind_opt(s, 16, k.predicted_x);
      bind_opt(s, 17, k.predicted_y);
      bind_opt(s, 18, k.predicted_error);
      bind_opt(s, 19, k.world_x);
      bind_opt(s, 20, k.world_y);
      bind_opt(s, 21, k.error);
      bind_opt(s, 22, k.cost);
      s.bind(23, static_cast<std::int64_t>(k.evaluations));
      s.bind(24, k.plan_time);
      s.bind(25, k.replanned ? 1 : 0);
      s.bind(26, k.executed ? 1 : 0);
      if (k.hit) {
        s.bind(27, *k.hit ? 1 : 0);
      } else {
        s.bind(27);
      }
      if (k.miss.empty()) {
        s.bind(28);
      } else {
        s.bind(28, k.miss);
      }
      if (k.on_opponent_half) {
        s.bind(29, *k.on_opponent_half ? 1 : 0);
      } else {
        s.bind(29);
      }
      s.bind(30, k.yaw);
      s.bind(31, k.pitch);
      s.bind(32, k.frames);
      s.bind(33, k.plans);
      bind_estimate_error(s, 34, k.estimate_error);
      s.exec();
    }
    auto& up = stmt(db,
                    "UPDATE matches SET rallies = rallies + 1, "
                    "robot_strikes = robot_strikes + ?, "
                    "robot_returns_on_table = robot_returns_on_table + ?, landed = landed + ?, "
                    "landing_error_sum = landing_error_sum + ?, score_robot = ?, "
                    "score_opponent = ?, robot_points = robot_points + ?, "
                    "opponent_points = opponent_points + ? WHERE id = ?");
    up.bind(1, r.executed);
    up.bind(2, r.returns_on_table);
    up.bind(3, r.landed);
    up.bind(4, r.landing_error_sum);
    up.bind(5, r.score_robot);
    up.bind(6, r.score_opponent);
    up.bind(7, r.robot_points);
    up.bind(8, r.opponent_points);
    up.bind(9, match_id);
    up.exec();
    if (r.events) insert_events(db, match_id, *r.events);
    tx.commit();
  }

  // A part of a match's event stream (store_events.cpp), in the caller's transaction if any.
  void insert_events(SQLite::Database& db, std::int64_t match_id, const EventRecord& part);

  void write_game(SQLite::Database& db, std::int64_t match_id, const match::GameOver& g) {
    SQLite::Transaction tx(db, SQLite::TransactionBehavior::IMMEDIATE);
    auto& ins = stmt(db,
                     "INSERT INTO games (match_id, idx, score_robot, score_opponent) "
                     "VALUES (?, ?, ?, ?)");
    ins.bind(1, match_id);
    ins.bind(2, g.game_index);
    ins.bind(3, g.score.first);
    ins.bind(4, g.score.second);
    ins.exec();
    auto& up = stmt(db, "UPDATE matches SET score_robot = 0, score_opponent = 0 WHERE id = ?");
    up.bind(1, match_id);
    up.exec();
    tx.commit();
  }

  void write_match_over(SQLite::Database& db, std::int64_t match_id, const match::MatchSummary& s,
                        const std::string& finished_at) {
    auto& up = stmt(db,
                    "UPDATE matches SET status = ?, finished_at = ?, winner = ?, rallies = ?, "
                    "robot_strikes = ?, robot_returns_on_table = ?, mean_landing_error = ?, "
                    "robot_points = ?, opponent_points = ?, event_hash = ?, "
                    "losses_infeasible = ?, losses_missed = ?, losses_out = ?, losses_net = ?, "
                    "median_position_error = ?, median_velocity_error = ?, "
                    "median_spin_error = ?, median_plans = ? WHERE id = ?");
    up.bind(1, s.stopped ? "stopped" : "finished");
    up.bind(2, finished_at);
    if (s.stopped) {
      up.bind(3);
    } else {
      up.bind(3, std::string(match::to_string(s.winner)));
    }
    up.bind(4, s.rallies);
    up.bind(5, s.robot_strikes);
    up.bind(6, s.robot_returns_on_table);
    // The summary's mean is 0 when nothing landed: null says so.
    auto& landed = stmt(db, "SELECT landed FROM matches WHERE id = ?");
    landed.bind(1, match_id);
    const bool any_landed = landed.executeStep() && landed.getColumn(0).getInt() > 0;
    landed.reset();
    if (any_landed) {
      up.bind(7, s.mean_landing_error);
    } else {
      up.bind(7);
    }
    up.bind(8, s.robot_points);
    up.bind(9, s.opponent_points);
    up.bind(10, api::hash_hex(s.event_hash));
    bind_robot_losses(up, 11, s.robot_losses);
    bind_estimate_error(up, 15, s.median_estimate_error);
    up.bind(18, s.median_plans);
    up.bind(19, match_id);
    up.exec();
  }

  // ---- reads ----

  static constexpr const char* kMatchColumns =
      "id, status, strategy, params, opponent, best_of, seed, pace, preset, started_at, "
      "finished_at, winner, score_robot, score_opponent, rallies, robot_strikes, "
      "robot_returns_on_table, landed, landing_error_sum, mean_landing_error, event_hash, robot, "
      "robot_description, sensing, camera, losses_infeasible, losses_missed, losses_out, "
      "losses_net, median_position_error, median_velocity_error, median_spin_error, "
      "median_plans";

  static json games_of(SQLite::Database& db, std::int64_t match_id, json* detail) {
    SQLite::Statement g(db,
                        "SELECT idx, score_robot, score_opponent FROM games WHERE match_id = ? "
                        "ORDER BY idx");
    g.bind(1, match_id);
    json games = json::array();
    while (g.executeStep()) {
      json score = json::array({g.getColumn(1).getInt(), g.getColumn(2).getInt()});
      if (detail) detail->push_back({{"index", g.getColumn(0).getInt()}, {"score", score}});
      games.push_back(std::move(score));
    }
    return games;
  }

  // The Match object of the current row of a SELECT kMatchColumns.
  static json encode_match(SQLite::Database& db, SQLite::Statement& m, json* games_detail) {
    const std::int64_t id = m.getColumn(0).getInt64();
    json out;
    out["id"] = id;
    out["status"] = m.getColumn(1).getString();
    out["strategy"] = m.getColumn(2).getString();
    out["params"] = parse_stored(m.getColumn(3).getString());
    out["opponent"] = m.getColumn(4).getString();
    out["best_of"] = m.getColumn(5).getInt();
    out["seed"] = static_cast<std::uint64_t>(m.getColumn(6).getInt64());
    out["pace"] = m.getColumn(7).getString();
    out["preset"] = m.getColumn(8).getString();
    out["robot"] = robot_of_row(m.getColumn(21), m.getColumn(22));
    out["sensing"] = m.getColumn(23).getString();
    out["camera"] = camera_of_row(m.getColumn(24));
    out["started_at"] = m.getColumn(9).getString();
    out["finished_at"] = opt_string(m.getColumn(10));
    out["winner"] = opt_string(m.getColumn(11));
    out["games"] = games_of(db, id, games_detail);
    out["score"] = json::array({m.getColumn(12).getInt(), m.getColumn(13).getInt()});
    out["rallies"] = m.getColumn(14).getInt();
    out["robot_strikes"] = m.getColumn(15).getInt();
    out["robot_returns_on_table"] = m.getColumn(16).getInt();
    const int landed = m.getColumn(17).getInt();
    if (!m.getColumn(19).isNull()) {
      out["mean_landing_error"] = m.getColumn(19).getDouble();
    } else if (landed > 0) {  // running (or ended without a summary): the running mean
      out["mean_landing_error"] = m.getColumn(18).getDouble() / landed;
    } else {
      out["mean_landing_error"] = nullptr;
    }
    out["robot_losses"] =
        robot_losses_of_row(m.getColumn(25), m.getColumn(26), m.getColumn(27), m.getColumn(28));
    out["median_estimate_error"] =
        estimate_error_of_row(m.getColumn(29), m.getColumn(30), m.getColumn(31));
    out["median_plans"] = opt_double(m.getColumn(32));
    out["event_hash"] = opt_string(m.getColumn(20));
    return out;
  }

  static constexpr const char* kStrikeColumns =
      "idx, serve, observed, truth, lead_time, target_x, target_y, objectives, feasible, "
      "reason, t, vx, vy, vz, predicted_x, predicted_y, world_x, world_y, error, "
      "predicted_error, cost, evaluations, plan_time, replanned, hit, miss, on_opponent_half, yaw, "
      "pitch, frames, plans, position_error, velocity_error, spin_error";

  static json encode_strike(SQLite::Statement& s) {
    json out;
    out["index"] = s.getColumn(0).getInt();
    out["serve"] = s.getColumn(1).getInt() != 0;
    out["incoming"] = {{"observed", parse_stored(s.getColumn(2).getString())},
                       {"truth", parse_stored(s.getColumn(3).getString())},
                       {"lead_time", s.getColumn(4).getDouble()}};
    out["target"] = json::array({s.getColumn(5).getDouble(), s.getColumn(6).getDouble()});
    out["objectives"] = parse_stored(s.getColumn(7).getString());
    out["feasible"] = s.getColumn(8).getInt() != 0;
    out["reason"] = opt_string(s.getColumn(9));
    out["time"] = s.getColumn(10).getDouble();
    out["racket_velocity"] = json::array(
        {s.getColumn(11).getDouble(), s.getColumn(12).getDouble(), s.getColumn(13).getDouble()});
    out["racket_angles"] = json::array({s.getColumn(27).getDouble(), s.getColumn(28).getDouble()});
    out["predicted_landing"] = xy(s.getColumn(14), s.getColumn(15));
    out["world_landing"] = xy(s.getColumn(16), s.getColumn(17));
    out["error"] = opt_double(s.getColumn(18));
    out["predicted_error"] = opt_double(s.getColumn(19));
    out["cost"] = opt_double(s.getColumn(20));
    out["evaluations"] = s.getColumn(21).getInt64();
    out["plan_time"] = s.getColumn(22).getDouble();
    out["replanned"] = s.getColumn(23).getInt() != 0;
    out["frames"] = s.getColumn(29).getInt();
    out["plans"] = s.getColumn(30).getInt();
    out["estimate_error"] =
        estimate_error_of_row(s.getColumn(31), s.getColumn(32), s.getColumn(33));
    out["hit"] = opt_bool(s.getColumn(24));
    out["miss"] = opt_string(s.getColumn(25));
    out["on_opponent_half"] = opt_bool(s.getColumn(26));
    return out;
  }

  // Rallies of a match with index > after, oldest first, at most `limit` (all for limit < 0).
  static json rallies_of(SQLite::Database& db, std::int64_t match_id, std::int64_t after,
                         int limit) {
    SQLite::Statement r(db,
                        "SELECT id, idx, game, server, winner, reason, detail, score_robot, "
                        "score_opponent FROM rallies WHERE match_id = ? AND idx > ? "
                        "ORDER BY idx LIMIT ?");
    r.bind(1, match_id);
    r.bind(2, after);
    r.bind(3, limit);
    SQLite::Statement s(db, std::string("SELECT ") + kStrikeColumns +
                                " FROM strikes WHERE rally_id = ? ORDER BY idx");
    json rallies = json::array();
    while (r.executeStep()) {
      json rally;
      rally["index"] = r.getColumn(1).getInt();
      rally["game"] = r.getColumn(2).getInt();
      rally["server"] = r.getColumn(3).getString();
      rally["winner"] = r.getColumn(4).getString();
      rally["reason"] = r.getColumn(5).getString();
      rally["detail"] = r.getColumn(6).getString();
      rally["score"] = json::array({r.getColumn(7).getInt(), r.getColumn(8).getInt()});
      json strikes = json::array();
      s.reset();
      s.bind(1, r.getColumn(0).getInt64());
      while (s.executeStep()) strikes.push_back(encode_strike(s));
      rally["strikes"] = std::move(strikes);
      rallies.push_back(std::move(rally));
    }
    return rallies;
  }

  static void require_match(SQLite::Database& db, std::int64_t id) {
    SQLite::Statement q(db, "SELECT 1 FROM matches WHERE id = ?");
    q.bind(1, id);
    if (!q.executeStep()) throw api::not_found("no match " + std::to_string(id));
  }

  static constexpr const char* kSessionColumns =
      "id, status, drill, strategy, params, seed, started_at, finished_at, fed, returned, "
      "return_rate, mean_error, median_error, p90_error, landing_map, preset, robot, "
      "robot_description, sensing, camera, median_position_error, median_velocity_error, "
      "median_spin_error";

  static json encode_session(SQLite::Statement& s) {
    json out;
    out["id"] = s.getColumn(0).getInt64();
    out["status"] = s.getColumn(1).getString();
    out["drill"] = parse_stored(s.getColumn(2).getString());
    out["strategy"] = s.getColumn(3).getString();
    out["params"] = parse_stored(s.getColumn(4).getString());
    out["seed"] = static_cast<std::uint64_t>(s.getColumn(5).getInt64());
    out["preset"] = s.getColumn(15).getString();
    out["robot"] = robot_of_row(s.getColumn(16), s.getColumn(17));
    out["sensing"] = s.getColumn(18).getString();
    out["camera"] = camera_of_row(s.getColumn(19));
    out["started_at"] = s.getColumn(6).getString();
    out["finished_at"] = opt_string(s.getColumn(7));
    out["fed"] = s.getColumn(8).isNull() ? json(nullptr) : json(s.getColumn(8).getInt());
    out["returned"] = s.getColumn(9).isNull() ? json(nullptr) : json(s.getColumn(9).getInt());
    out["return_rate"] = opt_double(s.getColumn(10));
    out["mean_error"] = opt_double(s.getColumn(11));
    out["median_error"] = opt_double(s.getColumn(12));
    out["p90_error"] = opt_double(s.getColumn(13));
    out["median_estimate_error"] =
        estimate_error_of_row(s.getColumn(20), s.getColumn(21), s.getColumn(22));
    out["landing_map"] = column_json(s.getColumn(14));
    return out;
  }

  std::filesystem::path file_;
  StoreOptions options_;
  int aborted_at_open_ = 0;
  int lock_fd_ = -1;  // the flock on <file>.lock

  std::unique_ptr<SQLite::Database> db_;  // the writer connection: the writer thread's only
  std::unordered_map<std::string, std::unique_ptr<SQLite::Statement>> statements_;

  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<Job> jobs_;
  int running_ = 0;
  bool stopping_ = false;
  std::string error_;
  std::thread thread_;
};

}  // namespace pingpong::store
