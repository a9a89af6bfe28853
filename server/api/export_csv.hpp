// The exports' CSV (issue 18, RFC 4180 through csv.hpp): one header row, then a record a row.
// Nested members are flattened with "_" ("world_landing_x", "incoming_observed_spin_z",
// "estimate_error_position"); a null is an empty field; the objectives are one field holding
// their JSON array. The columns are docs/api.md's, in its order.
#pragma once

#include <string>
#include <vector>

#include "server/store/rows.hpp"

namespace pingpong::api {

// The robot strikes of a match (GET /api/matches/{id}/strikes).
std::string strikes_csv(const std::vector<store::StrikeRecord>& strikes);
// Matches (GET /api/matches): a finished game a "r-o" in "games", separated by spaces.
std::string matches_csv(const std::vector<store::MatchRecord>& matches);
// A training session's balls (GET /api/training-sessions/{id}/balls).
std::string training_balls_csv(const std::vector<store::TrainingBallRecord>& balls);

// The header rows' column names, for the tests and docs.
std::vector<std::string> strike_csv_columns();
std::vector<std::string> match_csv_columns();
std::vector<std::string> training_ball_csv_columns();

}  // namespace pingpong::api
