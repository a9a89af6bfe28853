// The observer of play_match that writes a match's rows (Store::match_writer): the strikes are
// kept in memory during a rally; at on_point the rally (with what played it), its strikes and
// the match row's running totals (rallies, strikes, returns, landing error, score) are written in
// ONE transaction, and on_point returns once it is committed (StoreError, naming the match and
// the rally, when it failed: the match should end there); at on_game_over the game; at
// on_match_over the status "finished" (or "stopped" when summary.stopped), finished_at, winner
// (finished only) and the summary's totals and event hash (ended_row); at mark() a status (the
// match failed, or was stopped before it began). The game and the match's end are asynchronous
// (Store::flush() waits). The Store must outlive it.
//
// A rally lost in doubt (issue 20): when on_point fails after its connection was lost during its
// COMMIT and no replay resolved it (the database not back within outage_wait), the rally is not
// played (no point, the match fails, its end leaves the rally out), and what that COMMIT may have
// written is taken out once the database is back, found by its key (match, rally): the stored
// row, rallies and stream then say what the match's end announced. On PostgreSQL the take-out
// first locks the match row, so a lost COMMIT still running on the server is waited for, then
// taken out. A take-out not made is logged (an error naming the match and rally): the rally may
// stay in the rallies table and the row. Its statement failed or its connection was lost too
// often: the stream is still stored as sent, since the match's later parts replace what is stored
// from their first seq on (Store::Impl::write_part). No room was left to keep it or the server
// stopped first: the match's later writes may be dropped with it (its end, its mark, the rest of
// its stream), leaving the rally's part, its point never announced, as the stream's last.
// A replay in doubt (the rally's, a game's, a stream part's) locks the match row the same way
// before it looks its key up (Store::Impl::lock_match_row), so a lost COMMIT still running is
// found written once it lands, not written again (a duplicate key).
//
// The row as written (issue 20): the writer keeps what its committed writes left in the row
// (the score, the running totals, the games) and its ends, so row_as_written() answers the row
// get_match() will read once the queue is written, even while the end waits for a database that
// is not back (writes_kept()). The one place of these rules: the SQL below binds the same values.
//
// Attribution (schema/NNNN_attribution.sql): each rally records the strategy, its parameters and
// the coach's objectives it was played with. They start as the match row's strategy and params
// and the config's coach objectives (on_match_started); a RallyControl's coach_objectives (seen
// in before_rally, so call it after the control is filled) and play_with() change them from the
// next rally on.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/match/match.hpp"
#include "server/store/event_rows.hpp"
#include "server/store/rows.hpp"
#include "server/store/store.hpp"

namespace pingpong::store {

namespace database {
class Connection;
}

// The rows the match writer collects during a rally.
struct PendingStrike {
  StrikeRecord record;
  int engine_index = 0;  // StrikePlanInfo::strike_in_rally (the serve included, as `index`)
  bool executed = false;
};

struct PendingRally {
  RallyRecord rally;  // its strikes are in `strikes`
  std::vector<PendingStrike> strikes;
  // this rally's contribution to the match's running totals
  int executed = 0, returns_on_table = 0, landed = 0;
  double landing_error_sum = 0.0;
  int robot_points = 0, opponent_points = 0;
  std::optional<EventRecord> events;  // the rally's envelopes (store_events.cpp), if given
};

// What the committed rallies (and games) left in the match row's running columns: the values a
// rally whose COMMIT was in doubt and unresolved sets back when its lost COMMIT had written it.
struct RowTotals {
  int rallies = 0, robot_strikes = 0, returns = 0, landed = 0;
  double landing_error_sum = 0.0;
  std::pair<int, int> score{0, 0}, points{0, 0};
};

// The row's end by on_match_over: `row` with the summary's status ("stopped" or "finished"),
// `finished_at`, winner (finished only), totals, losses, medians and event hash as they are
// stored and read back (a non-finite value is null). The summary's mean landing error is 0 when
// nothing landed: it is null unless `landed` (the committed rallies' landings) > 0.
MatchRecord ended_row(MatchRecord row, const match::MatchSummary& summary,
                      const std::string& finished_at, int landed);

class MatchWriter final : public match::MatchObserver {
 public:
  // `initial`: what plays until told otherwise (the match row's strategy and params).
  // `events` (may be nullptr): the caller's buffer of the match's envelopes (event_rows.hpp); at
  // on_point the rally's are stored in the rally's transaction and taken out of it once it is
  // committed. When the write fails they stay in it, for the caller to store with its next part.
  MatchWriter(Store::Impl* store, std::int64_t match_id, Attribution initial,
              EventBuffer* events = nullptr);

  // The strategy (and its parameters, a JSON object's text) of the rallies that start from now
  // on (the coach's set_strategy).
  void play_with(std::string strategy, std::string params);
  // The coach's objectives of the rallies that start from now on.
  void play_with_objectives(std::vector<ObjectiveRecord> objectives);

  void on_match_started(const match::MatchConfig& config) override;
  void before_rally(int rally_index, match::RallyControl& control) override;
  void on_rally_started(int rally_index, match::Player server) override;
  void on_ball_incoming(const match::BallIncoming& ball) override;
  void on_strike_planned(const planner::StrikePlan& plan, const match::ShotIntent& intent,
                         const match::StrikePlanInfo& info) override;
  void on_strike_executed(const match::StrikeExecuted& s) override;
  void on_point(const match::PointEvent& p) override;
  void on_game_over(const match::GameOver& g) override;
  void on_match_over(const match::MatchSummary& summary) override;
  // Sets the match's status ("running", "finished", "stopped", "aborted"; std::invalid_argument
  // for another), finished_at now (none for running): Store::mark_match's write, asynchronous,
  // kept through an outage, and part of row_as_written(). A match that failed is marked
  // "aborted", one stopped before it began "stopped".
  void mark(std::string_view status);
  // The row as the writes made so far leave it once they are written: `created` (the row as
  // create_match wrote it: get_match then) with the committed rallies' score and totals, the
  // games, and the end (on_match_over's, mark()'s) as the SQL writes it; on PostgreSQL an end
  // over a row already ended is refused, as the fence refuses it. Not what another server's
  // sweep wrote (the fence: MatchFenced).
  MatchRecord row_as_written(const MatchRecord& created) const;

 private:
  // What a status write does to the projection (refused, as the fence refuses it, or applied).
  bool applies(std::string_view status) const;
  Store::Impl* store_;
  std::int64_t match_id_;
  EventBuffer* events_;  // the rally's envelopes, stored with it (may be nullptr)
  int game_ = 0;
  Attribution playing_;
  PendingRally rally_;
  match::BallIncoming incoming_;
  bool have_incoming_ = false;
  // What the committed writes left in the row (row_as_written): on_point's once it returned,
  // on_game_over's (its game; the score back to 0-0).
  std::pair<int, int> score_{0, 0};
  int rallies_ = 0, robot_strikes_ = 0, returns_ = 0, landed_ = 0;
  double landing_error_sum_ = 0.0;    // summed as the UPDATE sums it, in the same order
  std::pair<int, int> points_{0, 0};  // robot_points, opponent_points
  std::vector<std::pair<int, int>> games_;
  std::optional<MatchRecord> ended_;  // on_match_over's end (ended_row)
  std::string status_ = "running";    // the last status written (on_match_over's, mark()'s)
  std::optional<std::string> finished_at_;
  bool status_written_ = false;
  bool refused_ = false;  // an end refused (PostgreSQL): nothing more is written
};

}  // namespace pingpong::store
