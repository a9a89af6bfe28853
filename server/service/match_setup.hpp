// How a match and a training drill are configured from their requests' settings: shared by the
// CLI's `match` / `train` (server/main.cpp) and the services, so both play the same matches.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "engine/match/drill.hpp"
#include "engine/match/match.hpp"
#include "server/api/json_util.hpp"
#include "strategies/strategy.hpp"

namespace pingpong::service {

// The strategy `name` with its parameters (a JSON object or null) validated by the registry;
// ParamError becomes FieldError ("strategy", "params.<field>"), with `prefix` put before the field
// ("payload." for a WebSocket message).
std::unique_ptr<strategies::Strategy> make_strategy(const std::string& name,
                                                    const nlohmann::json& params,
                                                    const std::string& prefix = "");

// A match's configuration: rules best_of (FieldError "best_of"), preset "paper" | "default"
// (FieldError "preset"), the planner options of match_planner_options(preset), the seed, and the
// robot that plays (planner::with_robot on the robot's strike model), and how it senses the
// incoming ball (FieldError "camera.hz" and the like: api::sensing_problem).
match::MatchConfig make_match_config(const match::OpponentProfile& opponent, int best_of,
                                     const std::string& preset, std::uint64_t seed,
                                     const robot::RobotModel& robot,
                                     const match::SensingConfig& sensing = {});

// A drill's configuration: the robot's planner for `preset` (FieldError "preset"), the match's
// actuator noise, the seed, the robot, and its sensing (checked as the match's).
match::DrillConfig make_drill_config(const match::Drill& drill, const std::string& preset,
                                     std::uint64_t seed, const robot::RobotModel& robot,
                                     const match::SensingConfig& sensing = {});

// A monotonic clock in seconds (MatchConfig::clock).
double steady_seconds();

// A random seed for a request that gives none: below 2^53, so that JSON numbers hold it exactly.
std::uint64_t draw_seed();

}  // namespace pingpong::service
