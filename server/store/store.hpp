// The SQLite store (issue 7): every match, rally and strike, each match's event stream as its
// watchers got it (issue 18, Replay: store_events.cpp, event_rows.hpp), the training sessions
// and their balls, the strategies' stored configurations and the coach's objectives.
//
// One file, opened with open(): the migrations in schema/ are applied at open (each in one
// transaction, the version in PRAGMA user_version; a newer file is refused), WAL, a busy
// timeout, foreign keys on. Every write goes through ONE writer connection on its own thread (a
// queue of jobs, prepared statements cached on it); every read opens its own read-only
// connection, so reads run beside the writer. A Store is thread-safe.
//
// The queries answer docs/api.md's JSON objects (Match, Rally, Strike, TrainingSession, Stats;
// lists with "next_page_token"), so the REST layer forwards them. The decoding of the query
// strings into MatchFilter / PageRequest / StatsBy is in store_json.hpp.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/match/drill.hpp"
#include "engine/match/match.hpp"
#include "server/api/json_util.hpp"
#include "server/store/event_rows.hpp"
#include "server/store/rows.hpp"

namespace pingpong::store {

// The file cannot be opened, is not a database, is newer than the program, a migration failed,
// or a write failed (flush()). The message says which file and why.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What a match is played with (the Match object's settings).
struct MatchInfo {
  std::string strategy;                              // registry name ("corner")
  api::json params = api::json::object();            // the strategy's parameters, defaults filled
  std::string opponent;                              // the profile's name ("beginner", custom name)
  api::json opponent_profile = nullptr;              // api::encode_opponent(profile), or null
  int best_of = 5;
  std::uint64_t seed = 1;
  std::string pace = "fast";                         // "fast" | "realtime"
  std::string preset = "default";                    // "default" | "paper"
  std::string robot = "paper";                       // the robot's name ("wrist", custom name)
  api::json robot_description = nullptr;             // api::encode_robot(robot), or null
  std::string sensing = "state";                     // "camera" | "state" (match::to_string)
  api::json camera = nullptr;                        // api::encode_camera, or null (state)
};

// What a training session is played with.
struct TrainingInfo {
  api::json drill = api::json::object();  // the Drill as JSON (as given to decode_drill)
  std::string drill_name;                 // Drill::name
  std::string strategy;
  api::json params = api::json::object();
  std::uint64_t seed = 1;
  std::string preset = "default";
  std::string robot = "paper";             // as MatchInfo's
  api::json robot_description = nullptr;
  std::string sensing = "state";           // as MatchInfo's
  api::json camera = nullptr;
};

// A page of a list: page_size 1–200 (default 50); page_token from the previous answer's
// next_page_token ("" for the first page). A token that is not one of ours is a
// FieldError("page_token", …) when the query runs.
struct PageRequest {
  int page_size = 50;
  std::string page_token;
};

// GET /api/matches. Empty members do not filter. `from` / `to` are normalised ISO 8601 UTC
// times ("2026-12-13T00:00:00.000Z"): started_at ≥ from and started_at ≤ to (store_json.hpp turns
// a date into the start / end of that day). `result`: "won" (finished, winner robot) or "lost"
// (finished, winner opponent). Newest first.
struct MatchFilter {
  std::string strategy;
  std::string opponent;
  std::string result;  // "", "won", "lost"
  std::string status;  // "", "running", "finished", "stopped", "aborted"
  std::string from;
  std::string to;
  PageRequest page;
};

enum class StatsBy { kBoth, kStrategy, kOpponent };

struct StoreOptions {
  // The wall clock for started_at / finished_at / updated_at (tests inject one).
  std::function<std::chrono::system_clock::time_point()> clock;
  std::chrono::milliseconds busy_timeout{5000};
};

class Store {
 public:
  // Opens (creating when absent; the parent folder must exist) and migrates `file`. Then marks
  // every match and training session left "running" (by a crash) "aborted". Throws StoreError:
  // not a database, a database newer than this program ("…: schema version 9 is newer than this
  // program's 1"), a failed migration (rolled back; the file keeps its earlier version).
  static std::unique_ptr<Store> open(const std::filesystem::path& file, StoreOptions options = {});
  // The schema version this program writes (the number of the last migration in schema/).
  static int schema_version();

  ~Store();  // flushes the queue, stops the writer thread
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::filesystem::path& path() const;
  // How many matches and training sessions open() marked aborted.
  int aborted_at_open() const;
  // A read works (GET /api/health "database": "ok").
  bool healthy() const;
  // Waits until every queued write is committed. Throws StoreError if a queued write failed
  // since the last flush (the failure is also printed on standard error when it happens).
  void flush();

  // ---- matches ----
  // A new match row, status "running", started_at now. Synchronous: returns the new id.
  std::int64_t create_match(const MatchInfo& info);
  // An observer of play_match that writes the match's rows through the writer thread: the
  // strikes are kept in memory during a rally; at on_point the rally, its strikes and the match
  // row's running totals (rallies, strikes, returns, landing error, score) are written in ONE
  // transaction, and on_point returns once it is committed (StoreError, naming the match and the
  // rally, when it failed: the match should end there); at on_game_over the game; at
  // on_match_over the status "finished" (or "stopped" when summary.stopped), finished_at, winner
  // (finished only) and the summary's totals and event hash. The game and the match's end are
  // asynchronous (call flush() to wait). The Store must outlive it. With `events` (kept by the
  // caller, who fills it on the match thread; event_rows.hpp), at on_point the writer takes the
  // rally's envelopes out of it and stores them in the rally's transaction.
  std::unique_ptr<match::MatchObserver> match_writer(std::int64_t match_id,
                                                     EventBuffer* events = nullptr);
  // Sets a match's status ("running", "finished", "stopped", "aborted"), e.g. aborted when the
  // match thread failed; finished_at is set for every status but running. Asynchronous.
  // std::invalid_argument for another status.
  void mark_match(std::int64_t id, std::string_view status);
  // The match's status; ApiError 404 when there is none.
  std::string match_status(std::int64_t id) const;
  // How many matches have this status.
  int count_matches(std::string_view status) const;

  // {"matches": [Match, …], "next_page_token": string | null}, newest first.
  api::json list_matches(const MatchFilter& filter) const;
  // A Match's "robot" and a TrainingSession's is the Robot object (robot_rows.hpp); a Strike's
  // "racket_angles" its planned [ψ, θ].
  // Match with "games_detail": [{"index", "score": [r, o]}]; with include_rallies also
  // "rallies_detail": [Rally, …] (every rally with its strikes, oldest first). ApiError 404.
  // A Strike's "index" counts the robot's strikes in the rally, its serve included; "hit",
  // "miss" and "on_opponent_half" are null for a feasible serve (the engine reports no
  // execution for serves), false / null / false for a strike the planner found infeasible.
  api::json get_match(std::int64_t id, bool include_rallies = false) const;
  // {"rallies": [Rally, …], "next_page_token"}, oldest first. ApiError 404 for no such match.
  api::json list_rallies(std::int64_t match_id, const PageRequest& page) const;
  // {"by_strategy": [Stats…], "by_opponent": [Stats…]} (only the asked member for kStrategy /
  // kOpponent), each sorted by key. Over every match of the key (any status):
  //   rally_length_histogram counts rallies by their number of robot strikes (serves included);
  //   robot_strikes / returns_on_table / return_rate count executed returns (not serves), as the
  //   match summary does; mean/median_landing_error over the strikes that landed (null if none);
  //   landing_heatmap counts the landings on the opponent's half, 6 columns (x from −0.7625) by
  //   4 rows (y from the net), row 0 at the net. win_rate = wins / finished (null when 0).
  api::json stats(StatsBy by = StatsBy::kBoth) const;

  // ---- strategy configurations (versioned rows; the latest wins) ----
  void put_strategy_config(const std::string& strategy, const api::json& params);  // synchronous
  std::optional<api::json> strategy_config(const std::string& strategy) const;
  std::map<std::string, api::json> strategy_configs() const;  // the latest of each strategy

  // ---- the coach's objectives (versioned rows; the latest wins) ----
  // `objectives`: a JSON array of Objective objects (already validated by the caller).
  // Synchronous; returns {"objectives": […], "updated_at"}.
  api::json put_objectives(const api::json& objectives);
  // {"objectives": […], "updated_at": string | null} ([] and null when never set).
  api::json objectives() const;

  // ---- training sessions ----
  std::int64_t create_training_session(const TrainingInfo& info);  // status running; synchronous
  // The session's results and balls, status "finished", in one transaction. Asynchronous.
  void finish_training_session(std::int64_t id, const match::DrillResult& result);
  // "running", "finished", "aborted". Asynchronous. std::invalid_argument for another status.
  void mark_training_session(std::int64_t id, std::string_view status);
  // {"training_sessions": [TrainingSession without "balls"], "next_page_token"}, newest first.
  api::json list_training_sessions(const PageRequest& page) const;
  // TrainingSession with "balls" ([DrillRecord as `pingpong train --json`]). ApiError 404.
  api::json get_training_session(std::int64_t id) const;

  // ---- the event stream of a match (store_events.cpp, event_rows.hpp) ----
  // Stores a part of the stream (match_started, a game_over, match_over, a rally cut short).
  // Synchronous: it is committed when this returns. Throws as the writes do.
  void append_events(std::int64_t match_id, EventRecord part);
  // The parts holding the page's envelopes, oldest first: page_size envelopes (1–200) after the
  // page_token's seq (a token of this list only); with `rally`, only that rally's parts (its
  // events, and the game_over it ended a game with). ApiError 404 for no such match.
  EventPage list_events(std::int64_t match_id, const PageRequest& page,
                        std::optional<int> rally = std::nullopt) const;

  // ---- typed reads for the exports (rows.hpp; no JSON: server/api encodes them) ----
  // A match's robot strikes, oldest first (by rally, then strike); page_size / page_token as
  // list_rallies' (a token of this list only). ApiError 404 for no such match.
  StrikePage list_strikes(std::int64_t match_id, const PageRequest& page) const;
  // Every robot strike of a match, in the same order, not paged. ApiError 404.
  std::vector<StrikeRecord> strikes(std::int64_t match_id) const;
  // Every match `filter` keeps (its page is ignored), newest first, as list_matches orders them.
  std::vector<MatchRecord> matches(const MatchFilter& filter) const;
  // A training session's balls by index, paged as list_strikes. ApiError 404 for no session.
  TrainingBallPage list_training_balls(std::int64_t session_id, const PageRequest& page) const;
  // Every ball of a training session, not paged. ApiError 404.
  std::vector<TrainingBallRecord> training_balls(std::int64_t session_id) const;

  class Impl;

 private:
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pingpong::store
