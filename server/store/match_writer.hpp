// The observer of play_match that writes a match's rows (Store::match_writer): the strikes are
// kept in memory during a rally; at on_point the rally (with what played it), its strikes and
// the match row's running totals (rallies, strikes, returns, landing error, score) are written in
// ONE transaction, and on_point returns once it is committed (StoreError, naming the match and
// the rally, when it failed: the match should end there); at on_game_over the game; at
// on_match_over the status "finished" (or "stopped" when summary.stopped), finished_at, winner
// (finished only) and the summary's totals and event hash. The game and the match's end are
// asynchronous (Store::flush() waits). The Store must outlive it.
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
#include <vector>

#include "engine/match/match.hpp"
#include "server/store/event_rows.hpp"
#include "server/store/rows.hpp"
#include "server/store/store.hpp"

namespace pingpong::store {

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

class MatchWriter final : public match::MatchObserver {
 public:
  // `initial`: what plays until told otherwise (the match row's strategy and params).
  // `events` (may be nullptr): the caller's buffer of the match's envelopes (event_rows.hpp); at
  // on_point the rally's are taken out of it and stored in the rally's transaction.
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
  // The finished_at on_match_over's end is written with (nullopt before it): what the row says
  // once the end is written, even when it is kept through an outage.
  const std::optional<std::string>& finished_at() const { return finished_at_; }

 private:
  Store::Impl* store_;
  std::int64_t match_id_;
  EventBuffer* events_;  // the rally's envelopes, stored with it (may be nullptr)
  int game_ = 0;
  Attribution playing_;
  PendingRally rally_;
  match::BallIncoming incoming_;
  bool have_incoming_ = false;
  std::optional<std::string> finished_at_;
};

}  // namespace pingpong::store
