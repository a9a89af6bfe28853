// The recording half of a match (issue 18), shared by the server's matches (match_service) and
// the command line's (`pingpong match --db`, `pingpong evaluate --db`): an observer of play_match
// that writes the match's rows (store::Store::match_writer), turns every event into its envelope
// {"type", "match", "seq" (0, 1, … no gaps), "payload"} (server/api/event_api.hpp) once, stores
// those very envelopes as the match's event stream (a rally's in the rally's transaction, the
// rest as parts of their own), and publishes them to a Hub when it has one and, on a shared
// PostgreSQL, to the other servers (a notice per envelope; peer_feed.hpp). So a match played on
// the command line replays in the dashboard exactly like one the server played.
//
// What it does not do: pace, stop or take coach commands (the service's Run does, around it).
// One match, one thread (the match's); the Store must outlive it.
#pragma once

#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/match/match.hpp"
#include "server/api/json_util.hpp"
#include "server/hub/hub.hpp"
#include "server/store/event_rows.hpp"
#include "server/store/rows.hpp"

namespace pingpong::store {
class Store;
class MatchWriter;
}  // namespace pingpong::store

namespace pingpong::service {

class MatchRecorder final : public match::MatchObserver {
 public:
  // `started_match`: the Match as created (the match_started payload; also match_over's when the
  // final row cannot be read). `hub` may be nullptr (nothing published). Reads the match's row.
  MatchRecorder(store::Store& store, std::int64_t match_id, api::json started_match,
                hub::Hub* hub = nullptr);
  // `created`: the match's row as create_match wrote it (its Match is the match_started
  // payload); reads nothing, so it can be made while the database is away.
  MatchRecorder(store::Store& store, store::MatchRecord created, hub::Hub* hub = nullptr);
  ~MatchRecorder() override;
  MatchRecorder(const MatchRecorder&) = delete;
  MatchRecorder& operator=(const MatchRecorder&) = delete;

  // Coach changes from `rally_index` on: announced (objectives_changed, strategy_changed) and
  // attributed to the rallies that follow. Call them in before_rally, before this one's.
  void objectives_changed(int rally_index, const std::vector<planner::Objective>& objectives);
  void strategy_changed(int rally_index, const std::string& name, const api::json& params);

  void on_match_started(const match::MatchConfig& c) override;
  void before_rally(int rally_index, match::RallyControl& control) override;
  void on_rally_started(int rally_index, match::Player server) override;
  void on_ball_incoming(const match::BallIncoming& ball) override;
  void on_strike_planned(const planner::StrikePlan& plan, const match::ShotIntent& intent,
                         const match::StrikePlanInfo& info) override;
  void on_strike_executed(const match::StrikeExecuted& strike) override;
  void on_ball_landed(const match::BallLanded& landing) override;
  // The point is announced only once its rally is committed (returns then): a rally a watcher
  // saw end is in the database even if the process is killed the next instant. A failed write
  // throws: the match should end there, aborted; the point is then not sent, its seq is the
  // match_over's, and the rally's envelopes sent before it are stored by finish().
  void on_point(const match::PointEvent& point) override;
  void on_game_over(const match::GameOver& game) override;
  void on_match_over(const match::MatchSummary& summary) override;
  // Sets the match's status through its writer (store::MatchWriter::mark): "aborted" when
  // play_match threw, "stopped" for a match stopped before it began. Call it before finish().
  void mark(std::string_view status);

  // The end, whatever it was (over, stopped, failed, never played): stores what is left of the
  // stream, waits for the store, reads the final row and sends match_over (the hub's last
  // message of the match). While the match's end is kept for a database that is not back, the
  // match_over carries the row as it will be written (store::MatchWriter::row_as_written) and
  // the rest of the stream is kept after it, its notice to the other servers with its last part.
  // Call it once, after play_match returned or threw (and after mark() when it threw). Never
  // throws: what fails is logged, and a failure of the store's queued writes (the games, the
  // match's end) is kept for store_error().
  void finish() noexcept;
  // The store's failure seen by finish() (nullptr: none): the command line rethrows it, so that
  // a match whose rows could not be written is an error, as it was before the recorder.
  std::exception_ptr store_error() const { return store_error_; }

 private:
  hub::Message envelope(const std::string& type, api::json payload);
  // `announced`: told to the other servers (false: its part carries the notice, kept).
  void publish(const hub::Message& text, bool last = false, bool announced = true);
  void announce(const std::string& text, bool last);
  void emit(const std::string& type, api::json payload);
  // `kept`: after the match's end, kept for a database that is not back (keep_events), with
  // `notice` (an event notice's body; "": none).
  void store_part(std::optional<int> rally, bool kept = false, const std::string& notice = {});

  store::Store& store_;
  std::int64_t id_;
  api::json started_match_;
  store::MatchRecord created_;  // the row as created (row_as_written's base)
  hub::Hub* hub_;
  store::EventBuffer events_;  // the envelopes not yet stored (declared before the writer: it
                               // holds a pointer to them)
  std::unique_ptr<store::MatchWriter> writer_;
  std::uint64_t seq_ = 0;
  std::optional<int> rally_in_play_;  // the rally the envelopes in events_ belong to
  std::optional<int> last_rally_;     // the last rally that ended (a game_over's)
  std::pair<int, int> score_{0, 0}, games_{0, 0};  // after the last committed rally / game
  std::exception_ptr store_error_;
};

// The Match as its row reads now, without games_detail (the payload of match_started and
// match_over).
api::json match_payload(store::Store& store, std::int64_t match_id);

}  // namespace pingpong::service
