// The JSON encoding of a match's events for the WebSocket (docs/api.md, "WebSocket /ws": the
// event table). Each event goes out as {"type", "match", "seq", "payload"}; these functions build
// the payloads, event_message the envelope.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/match/match.hpp"
#include "server/api/json_util.hpp"
#include "server/api/plan_api.hpp"  // encode_objectives, used by the events

namespace pingpong::api {

// {"type": type, "match": match_id, "seq": seq, "payload": payload}.
// Every match event's "type", in the order a match sends them (docs/api.md's table; the AsyncAPI
// document has a message for each).
inline constexpr std::string_view kEventTypes[] = {
    "match_started",   "rally_started", "ball_incoming",      "strike_planned",
    "strike_executed", "ball_landed",   "point",              "game_over",
    "objectives_changed", "strategy_changed", "match_over"};

json event_message(const std::string& type, std::int64_t match_id, std::uint64_t seq,
                   json payload);

// rally_started: {"rally", "server", "score": [r, o], "games": [r, o]}.
json encode_rally_started(int rally, match::Player server, std::pair<int, int> score,
                          std::pair<int, int> games);
// ball_incoming: {"rally", "strike", "serve", "lead_time", "times", "positions", "truth",
// "observed", "observed_bounce_time", "frames": [{"t", "p"}…], "track": [{"t", "p", "sd"}…]}
// (frames and track empty in state sensing; sensing_api.hpp).
json encode_ball_incoming(const match::BallIncoming& ball);
// strike_planned: {"rally", "strike", "serve", "target", "objectives", "feasible", "reason",
// "time", "racket_velocity", "racket_angles" ([ψ, θ]), "racket_normal", "contact_point", "predicted_landing", "predicted_path", "cost",
// "evaluations", "plan_time", "replanned", "sensing", "frames", "plans", "estimate_error"
// (null without a committed plan)}. With a compensation that lands, the strike, contact
// point, landing and path are the world model's (what is played); otherwise the linear model's.
// Infeasible: reason a string, contact_point / predicted_landing null, predicted_path [].
json encode_strike_planned(const planner::StrikePlan& plan, const match::ShotIntent& intent,
                           const match::StrikePlanInfo& info);
// The planned strike's outgoing flight from the contact to the landing, sampled every
// match::kDisplayStep (the last sample at the landing): the world model at nominal coefficients
// with a landing compensation, else the planner's linear model. Empty when infeasible.
std::vector<physics::Vec3> predicted_path(const planner::StrikePlan& plan);
// strike_executed: {"rally", "strike", "hit", "miss", "contact_time", "contact_point",
// "racket_angles", "racket_normal" (the face as executed, with the actuator's error), "landed",
// "hit_net", "landing", "on_opponent_half", "target", "error", "times", "positions"}.
// miss: null or world::to_string; landing and error null unless landed.
json encode_strike_executed(const match::StrikeExecuted& strike);
// ball_landed: {"rally", "struck_by", "position", "side", "on_table"}.
json encode_ball_landed(const match::BallLanded& landing);
// point: {"rally", "winner", "reason", "detail", "score", "games"}.
json encode_point(const match::PointEvent& point);
// game_over: {"game", "score", "games"}.
json encode_game_over(const match::GameOver& game);

}  // namespace pingpong::api
