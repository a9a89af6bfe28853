// The JSON encoding of a played match's summary (`pingpong match --json`, later the REST API).
#pragma once

#include <cstdint>
#include <string>

#include "engine/match/match.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::api {

// {"winner": "robot"|"opponent", "games": [[robot, opponent], …], "rallies", "robot_strikes",
//  "robot_returns_on_table", "mean_landing_error" [m], "robot_losses": {"infeasible",
//  "missed", "out", "net"}, "median_estimate_error": {"position", "velocity", "spin"},
//  "median_plans", "robot_points", "opponent_points",
//  "event_hash" (16 hex digits, a string: JSON numbers lose 64-bit integers), "seed" (a number),
//  "strategy", "opponent"}.
json encode_match_summary(const match::MatchSummary& summary, std::uint64_t seed,
                          const std::string& strategy, const std::string& opponent);

// The event hash as 16 lower-case hex digits.
std::string hash_hex(std::uint64_t hash);

}  // namespace pingpong::api
