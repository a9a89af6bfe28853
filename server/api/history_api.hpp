// The history's JSON (issue 18, "Typed rows, JSON at the edge"): the store's rows
// (server/store/rows.hpp) as docs/api.md's Match, Rally, Strike, TrainingSession, TrainingBall,
// Stats and Objectives objects, and the store's errors as the API's: store::NotFound → 404,
// store::BadQuery → FieldError (400 naming the field). One encoder per object: the exports'
// strikes and balls are the Rally's and the TrainingSession's with a few more members.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "server/api/errors.hpp"
#include "server/api/json_util.hpp"
#include "server/store/rows.hpp"
#include "server/store/store.hpp"

namespace pingpong::api {

// Runs `f` (a call of the store), its NotFound as ApiError 404, its BadQuery as FieldError.
template <class F>
auto store_call(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const store::NotFound& e) {
    throw not_found(e.what());
  } catch (const store::BadQuery& e) {
    throw FieldError(e.field(), e.reason());
  }
}

// ---- encoders ----

// [{"quantity", "goal", "weight"}, …]
json encode_objective_records(const std::vector<store::ObjectiveRecord>& objectives);
// The Robot object of a row: its stored description, else the named robot's ("paper",
// "wrist"), else {"name": name}.
json encode_robot_of(const std::string& name, const std::optional<std::string>& description);

// A Match (without "games_detail").
json encode_match(const store::MatchRecord& match);
// A Match with "games_detail": [{"index", "score"}].
json encode_match_with_games(const store::MatchRecord& match);
// {"matches": [Match, …], "next_page_token": string | null}
json encode_match_page(const store::MatchPage& page);

// A Strike of a Rally; with `with_rally` the export's: "rally" and "game" first.
json encode_strike(const store::StrikeRecord& strike, bool with_rally = false);
// {"strikes": [Strike with rally and game, …], "next_page_token": string | null}
json encode_strike_page(const store::StrikePage& page);

// A Rally with its "strategy", "params" and "objectives" (null when not known) and its strikes.
json encode_rally(const store::RallyRecord& rally);
// {"rallies": [Rally, …], "next_page_token": string | null}
json encode_rally_page(const store::RallyPage& page);

// A TrainingSession (without "balls").
json encode_training_session(const store::TrainingSessionRecord& session);
// {"training_sessions": [TrainingSession, …], "next_page_token": string | null}
json encode_training_session_page(const store::TrainingSessionPage& page);
// A training ball as `pingpong train --json` writes it; with `with_evaluations` the export's.
json encode_training_ball(const store::TrainingBallRecord& ball, bool with_evaluations = true);
// {"balls": [TrainingBall, …], "next_page_token": string | null}
json encode_training_ball_page(const store::TrainingBallPage& page);

// {"by_strategy": [Stats…], "by_opponent": [Stats…]} (the asked members).
json encode_stats(const store::StatsRecords& stats);
// {"objectives": […], "updated_at": string | null}
json encode_objectives(const store::ObjectivesRecord& objectives);

// ---- the store's reads as the REST API answers them (errors mapped by store_call) ----

// GET /api/matches/{id}: the Match with "games_detail"; with `include_rallies` also
// "rallies_detail": [Rally, …], read in one snapshot.
json match_json(const store::Store& store, std::int64_t id, bool include_rallies = false);
// GET /api/training-sessions/{id}: the TrainingSession with its "balls".
json training_session_json(const store::Store& store, std::int64_t id);
// GET /api/stats.
json stats_json(const store::Store& store, const store::StatsQuery& query = {});

}  // namespace pingpong::api
