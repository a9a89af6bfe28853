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
// Its SQL goes through the database seam (database/connection.hpp: connections, prepared
// statements, columns, transactions; `?` placeholders, `INSERT … RETURNING id`), implemented for
// SQLite over SQLiteCpp (database/sqlite.cpp) and, built with -DPINGPONG_POSTGRES=ON, for
// PostgreSQL over libpqxx (database/postgres.cpp, issue 20). Opening is the backend's own
// (store_open.cpp): a SQLite file's lock and PRAGMA user_version, a PostgreSQL database's
// version table and the servers' leases (store_leases.cpp).
//
// The store takes and answers plain rows (rows.hpp) and knows nothing of the API (issue 18):
// server/api/history_api.hpp encodes them as docs/api.md's JSON and maps the store's errors
// (errors.hpp: NotFound, BadQuery naming the field) to 404 / 400; server/api/history_query.hpp
// decodes the query strings into MatchFilter / PageRequest / StatsQuery.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/match/drill.hpp"
#include "engine/match/match.hpp"
#include "server/store/errors.hpp"
#include "server/store/event_rows.hpp"
#include "server/store/notices.hpp"
#include "server/store/rows.hpp"

namespace pingpong::store {

class MatchWriter;

// A planner's objectives as the store's rows ({"quantity", "goal", "weight"}).
std::vector<ObjectiveRecord> objective_records(const std::vector<planner::Objective>& terms);

// What a match is played with (the Match object's settings).
struct MatchInfo {
  std::string strategy;             // registry name ("corner")
  Json params = Json::object();     // the strategy's parameters, defaults filled
  std::string opponent;             // the profile's name ("beginner", custom name)
  Json opponent_profile = nullptr;  // the profile as JSON (api::encode_opponent), or null
  int best_of = 5;
  std::uint64_t seed = 1;
  std::string pace = "fast";         // "fast" | "realtime"
  std::string preset = "default";    // "default" | "paper"
  std::string robot = "paper";       // the robot's name ("wrist", custom name)
  Json robot_description = nullptr;  // the Robot object (api::encode_robot), or null
  std::string sensing = "state";     // "camera" | "state" (match::to_string)
  Json camera = nullptr;             // {"hz", "sigma", "latency"}, or null (state)
};

// What a training session is played with.
struct TrainingInfo {
  Json drill = Json::object();  // the Drill as JSON (as given to decode_drill)
  std::string drill_name;       // Drill::name
  std::string strategy;
  Json params = Json::object();
  std::uint64_t seed = 1;
  std::string preset = "default";
  std::string robot = "paper";  // as MatchInfo's
  Json robot_description = nullptr;
  std::string sensing = "state";  // as MatchInfo's
  Json camera = nullptr;
};

// A page of a list: page_size 1–200 (default 50); page_token from the previous answer's
// next_page_token ("" for the first page). A page_size out of range is a BadQuery("page_size"),
// a token that is not one of ours a BadPageToken, when the query runs.
struct PageRequest {
  int page_size = 50;
  std::string page_token;
};

// GET /api/matches. Empty members do not filter. `from` / `to` are normalised ISO 8601 UTC
// times ("2026-12-13T00:00:00.000Z"): started_at ≥ from and started_at ≤ to
// (api::decode_match_filter turns a date into the start / end of that day). `result`: "won"
// (finished, winner robot) or "lost" (finished, winner opponent). Newest first.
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

// GET /api/stats: the groups asked, over the matches started in [from, to] (normalised times as
// MatchFilter's; empty: unbounded).
struct StatsQuery {
  StatsBy by = StatsBy::kBoth;
  std::string from;
  std::string to;
};

// "2026-12-13T05:44:53.123Z" (UTC, milliseconds): the store's times.
std::string format_time(std::chrono::system_clock::time_point t);

struct StoreOptions {
  // The wall clock for started_at / finished_at / updated_at (tests inject one).
  std::function<std::chrono::system_clock::time_point()> clock;
  std::chrono::milliseconds busy_timeout{5000};
  // PostgreSQL (issue 20): a server whose heartbeat is older than this is gone, and its running
  // matches and sessions are marked aborted by the others; each server renews its own every
  // third of it.
  std::chrono::milliseconds lease{15000};
  // PostgreSQL: whether this store sweeps the expired leases of other servers (at open and with
  // each heartbeat). `pingpong serve` does, with a PeerFeed that ends those matches' streams;
  // the command line's short-lived stores leave it to the servers.
  bool sweep = true;
  // PostgreSQL: how long a write waits for a lost connection to come back (the database
  // restarting) before it fails; after that writes fail at once until it is back, except the
  // status updates (match over, aborted, …), kept and written then (writer_thread.hpp).
  std::chrono::milliseconds outage_wait{10000};
};

class Store {
 public:
  // Opens (creating when absent; the parent folder must exist) and migrates `file`. Then marks
  // every match and training session left "running" (by a crash) "aborted". Throws StoreError:
  // not a database, a database newer than this program ("…: schema version 9 is newer than this
  // program's 1"), a failed migration (rolled back; the file keeps its earlier version).
  static std::unique_ptr<Store> open(const std::filesystem::path& file, StoreOptions options = {});
  // `target` a file's path (as above) or a postgresql:// URL (issue 20, database/postgres.hpp:
  // the password from PGPASSWORD or ~/.pgpass): migrated with schema/postgresql/, the version
  // in the table pingpong_schema_version. Several servers may share it: each holds a lease
  // (store_leases.cpp) and open() marks aborted only the running rows of servers whose lease has
  // expired. StoreError when this program was built without PostgreSQL (libpqxx-dev).
  static std::unique_ptr<Store> open_target(const std::string& target, StoreOptions options = {});
  // True for a postgresql:// (or postgres://) URL.
  static bool is_url(const std::string& target);
  // The schema version this program writes (the number of the last migration in schema/).
  static int schema_version();

  ~Store();  // flushes the queue, stops the writer thread
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // The file, or the URL (without a password) of a PostgreSQL store.
  const std::filesystem::path& path() const;
  // How many matches and training sessions open() marked aborted.
  int aborted_at_open() const;
  // PostgreSQL: this server's id in the servers table (schema/0007_leases.sql); "" for SQLite.
  const std::string& server_id() const;
  // PostgreSQL: marks aborted the running matches and sessions whose server's lease has expired
  // (or that name none), forgets expired servers; how many rows it marked. open() does it, and
  // the heartbeat after each renewal. A row another transaction holds is left for a later sweep;
  // a sweep whose statement fails (a table lock outlasting its lock_timeout) marks nothing and
  // answers 0, logged; one replayed after its COMMIT was lost answers what its mark finds
  // (store_leases.cpp). 0 for SQLite (one writer: open() marks every running row).
  int sweep_expired_leases();
  // ---- several servers on one database (issue 20; notices.hpp, store_notices.cpp) ----
  // True when other servers may share the database (PostgreSQL).
  bool shared() const;
  // Tells every other server on the database (their notice_feed()s) `topic` (one word) and
  // `body`, after every write queued before it: asynchronous, on the writer thread. Nothing for
  // SQLite. std::invalid_argument for a topic with a space or a body over kMaxNoticeBody bytes.
  void send_notice(const std::string& topic, const std::string& body);
  static constexpr std::size_t kMaxNoticeBody = 7000;  // PostgreSQL's NOTIFY takes < 8000
  // The other servers' notices, on a connection of its own; nullptr for SQLite. StoreError.
  std::unique_ptr<NoticeFeed> notice_feed() const;
  // `callback` gets the matches a sweep marked aborted because their server's lease expired,
  // on the heartbeat's thread after the sweep's commit, under a lock of the store (it must be
  // quick: queue them); at once, with those open() marked. One callback; setting an empty one
  // returns once no call is in flight, and stops the calls.
  void on_leases_expired(std::function<void(const std::vector<std::int64_t>&)> callback);

  // Copies this store's whole history (matches with their games, rallies, strikes and event
  // streams, the settings' versions, training sessions with their balls) into `target`, which
  // must hold none, keeping every id: `pingpong migrate-db FROM TO` (store_copy.cpp). One
  // snapshot of this store, one transaction on the target (nothing is copied when it fails).
  // Answers each table's rows copied. StoreError.
  std::vector<std::pair<std::string, std::int64_t>> copy_history_into(Store& target) const;

  // A read works and, on PostgreSQL, the writer is connected (GET /api/health "database":
  // "ok"); a writer whose connection was lost is told to reconnect (not waited for).
  bool healthy() const;
  // Waits until every queued write is committed. Throws StoreError if a queued write failed
  // since the last flush (the failure is also printed on standard error when it happens, or,
  // during a database outage, counted in the line that says it is back), or when writes are
  // kept for a database that is not back yet (PostgreSQL: writer_thread.hpp, kDeferred).
  void flush();
  // Whether writes are kept for a database that is not back yet (PostgreSQL: an outage past
  // outage_wait; a match's end among them): after flush(), their order is the one to follow.
  bool writes_kept() const;

  // ---- matches ----
  // A new match row, status "running", started_at now. Synchronous: returns the new id.
  std::int64_t create_match(const MatchInfo& info);
  // An observer of play_match that writes the match's rows through the writer thread
  // (match_writer.hpp); its rallies are attributed to the match's strategy and parameters until
  // MatchWriter::play_with says otherwise. With `events` (kept by the caller, who fills it on the
  // match thread; event_rows.hpp), at on_point the writer takes the rally's envelopes out of it
  // and stores them in the rally's transaction. The Store must outlive it.
  std::unique_ptr<MatchWriter> match_writer(std::int64_t match_id, EventBuffer* events = nullptr);
  // The same for `created` (the match's row as create_match wrote it), without reading it: a
  // writer made while the database is away (its end, MatchWriter::mark, is kept for it).
  std::unique_ptr<MatchWriter> match_writer(const MatchRecord& created,
                                            EventBuffer* events = nullptr);
  // Sets a match's status ("running", "finished", "stopped", "aborted"), e.g. aborted when the
  // match thread failed; finished_at is set for every status but running. Asynchronous.
  // std::invalid_argument for another status. A match with a writer is marked through it
  // (MatchWriter::mark), which then knows the row it leaves (row_as_written).
  void mark_match(std::int64_t id, std::string_view status);
  // The match's status; NotFound when there is none.
  std::string match_status(std::int64_t id) const;
  // How many matches have this status.
  int count_matches(std::string_view status) const;

  // The matches `filter` keeps, newest first, a page of them.
  MatchPage list_matches(const MatchFilter& filter) const;
  // One match. NotFound.
  MatchRecord get_match(std::int64_t id) const;
  // One match with every rally and its strikes, oldest first, in one snapshot. NotFound.
  // A Strike's `index` counts the robot's strikes in the rally, its serve included; `hit`,
  // `miss` and `on_opponent_half` are nullopt for a feasible serve (the engine reports no
  // execution for serves), false / nullopt / false for a strike the planner found infeasible.
  MatchDetail get_match_detail(std::int64_t id) const;
  // A match's rallies with their strikes, oldest first. NotFound for no such match.
  RallyPage list_rallies(std::int64_t match_id, const PageRequest& page) const;
  // The aggregates per strategy and / or per opponent, each sorted by key, over the matches
  // started in [query.from, query.to]. By opponent everything counts under the match's
  // opponent. By strategy, matches / finished / wins count under the match's starting strategy,
  // and the rallies and strikes under the strategy that played them (a strategy set mid-match
  // may have rallies and no matches):
  //   rally_length_histogram counts rallies by their number of robot strikes (serves included);
  //   robot_strikes / returns_on_table count executed returns (not serves), as the match
  //   summary does; mean/median_landing_error over the strikes that landed (nullopt if none);
  //   heat counts the landings on the opponent's half on HeatGrid.
  StatsRecords stats(const StatsQuery& query = {}) const;

  // ---- strategy configurations (versioned rows; the latest wins) ----
  void put_strategy_config(const std::string& strategy, const Json& params);  // synchronous
  std::optional<Json> strategy_config(const std::string& strategy) const;
  std::map<std::string, Json> strategy_configs() const;  // the latest of each strategy

  // ---- the coach's objectives (versioned rows; the latest wins) ----
  // Already validated by the caller. Synchronous; answers what objectives() will.
  ObjectivesRecord put_objectives(const std::vector<ObjectiveRecord>& objectives);
  ObjectivesRecord objectives() const;

  // ---- training sessions ----
  std::int64_t create_training_session(const TrainingInfo& info);  // status running; synchronous
  // The session's results and balls, status "finished", in one transaction. Asynchronous.
  void finish_training_session(std::int64_t id, const match::DrillResult& result);
  // "running", "finished", "aborted". Asynchronous. std::invalid_argument for another status.
  void mark_training_session(std::int64_t id, std::string_view status);
  // Newest first, a page of them.
  TrainingSessionPage list_training_sessions(const PageRequest& page) const;
  // One session. NotFound.
  TrainingSessionRecord get_training_session(std::int64_t id) const;

  // ---- the event stream of a match (store_events.cpp, event_rows.hpp) ----
  // Who appends a part: the server that plays the match, or one whose sweep aborted it and ends
  // its stream (PeerFeed: the match_over). On PostgreSQL a player's part is written only into a
  // match of this server's that no sweep aborted (its own end included), checked in the part's
  // transaction; a sweeper's only into a match a sweep aborted. Otherwise nothing is written.
  enum class Appender { kPlayer, kSweeper };
  // Stores a part of the stream (match_started, a game_over, match_over, a rally cut short).
  // Synchronous: it is committed when this returns. Throws as the writes do.
  void append_events(std::int64_t match_id, EventRecord part, Appender by = Appender::kPlayer);
  // A player's part as append_events stores it, asynchronously, and kept through an outage like
  // the status updates: the end of a match's stream while its end waits for the database
  // (writes_kept()), written after it, in order. With a `topic`, the notice (send_notice's) goes
  // in the part's transaction: the other servers hear of it once it is stored, and only then.
  void keep_events(std::int64_t match_id, EventRecord part, const std::string& topic = {},
                   const std::string& body = {});
  // The parts holding the page's envelopes, oldest first: page_size envelopes (1–200) after the
  // page_token's seq (a token of this list only); with `rally`, only that rally's parts (its
  // events, and the game_over it ended a game with). store::NotFound for no such match.
  EventPage list_events(std::int64_t match_id, const PageRequest& page,
                        std::optional<int> rally = std::nullopt) const;
  // The parts holding the envelopes with seq > after_seq, page_size (1–200) of them, as
  // list_events' pages (a server catching up with another's match). NotFound.
  EventPage list_events_after(std::int64_t match_id, std::int64_t after_seq, int page_size) const;
  // The largest seq of a match's stored stream (-1: none stored).
  std::int64_t last_event_seq(std::int64_t match_id) const;

  // ---- strikes and balls (the exports) ----
  // A match's robot strikes, oldest first (by rally, then strike); page_size / page_token as
  // list_rallies' (a token of this list only). NotFound for no such match.
  StrikePage list_strikes(std::int64_t match_id, const PageRequest& page) const;
  // Every robot strike of a match, in the same order, not paged. NotFound.
  std::vector<StrikeRecord> strikes(std::int64_t match_id) const;
  // Every match `filter` keeps (its page is ignored), newest first, as list_matches orders them.
  std::vector<MatchRecord> matches(const MatchFilter& filter) const;
  // A training session's balls by index, paged as list_strikes. NotFound for no session.
  TrainingBallPage list_training_balls(std::int64_t session_id, const PageRequest& page) const;
  // Every ball of a training session, not paged. NotFound.
  std::vector<TrainingBallRecord> training_balls(std::int64_t session_id) const;

  class Impl;

 private:
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pingpong::store

// The match writer Store::match_writer answers (needs Store::Impl declared above).
#include "server/store/match_writer.hpp"  // IWYU pragma: export
