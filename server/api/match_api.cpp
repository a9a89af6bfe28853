#include "server/api/match_api.hpp"

#include <cstdio>

#include "server/api/sensing_api.hpp"

namespace pingpong::api {

std::string hash_hex(std::uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

json encode_match_summary(const match::MatchSummary& summary, std::uint64_t seed,
                          const std::string& strategy, const std::string& opponent) {
  json games = json::array();
  for (const auto& g : summary.games) games.push_back(json::array({g.first, g.second}));
  json out;
  out["winner"] = match::to_string(summary.winner);
  out["games"] = games;
  out["rallies"] = summary.rallies;
  out["robot_strikes"] = summary.robot_strikes;
  out["robot_returns_on_table"] = summary.robot_returns_on_table;
  out["mean_landing_error"] = summary.mean_landing_error;
  out["robot_losses"] = encode_robot_losses(summary.robot_losses);
  out["median_estimate_error"] = encode_estimate_error(summary.median_estimate_error);
  out["median_plans"] = summary.median_plans;
  out["robot_points"] = summary.robot_points;
  out["opponent_points"] = summary.opponent_points;
  out["event_hash"] = hash_hex(summary.event_hash);
  out["seed"] = seed;
  out["strategy"] = strategy;
  out["opponent"] = opponent;
  return out;
}

}  // namespace pingpong::api
