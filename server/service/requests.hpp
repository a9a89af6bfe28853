// The service requests' JSON decoders (issue 10): POST /api/matches' MatchRequest,
// POST /api/training-sessions' TrainingRequest and the WebSocket set_strategy payload
// (docs/api.md). Pure: they check the shapes and the strategy's name against strategies::Registry,
// and touch no store, settings or thread; the services fill in what comes from the settings (a
// strategy's stored config when "params" is absent) and validate the parameters with make_strategy
// (match_setup.hpp). Errors are FieldErrors naming the member.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "engine/match/drill.hpp"
#include "engine/match/opponent.hpp"
#include "server/api/json_util.hpp"
#include "server/api/robot_api.hpp"
#include "engine/match/robot_turn.hpp"

namespace pingpong::service {

// A MatchRequest's "pace" (the OpenAPI document's enum).
inline constexpr std::string_view kPaces[] = {"fast", "realtime"};

// docs/api.md MatchRequest. FieldError "request" (not an object), "strategy" (missing, not a
// string, unknown: the message lists the known ones), "opponent…", "best_of" (not an integer in
// [0, 99]; the rules' own check is make_match_config's), "seed", "pace", "preset", "robot…"
// (api::decode_robot), "sensing", "camera…" (api::decode_sensing: "camera.hz"), or an unknown
// member.
struct MatchRequest {
  std::string strategy;
  std::optional<api::json> params;  // as sent (null counts as {}); absent: the stored config
  api::json opponent_value;         // as sent: a profile's name or a custom profile
  match::OpponentProfile opponent;
  int best_of = 5;
  std::optional<std::uint64_t> seed;  // absent: drawn by the service
  std::string pace = "fast";          // "fast" | "realtime"
  std::string preset = "default";     // "default" | "paper"
  api::RobotChoice robot = api::named_robot(api::kMatchRobot);  // absent: the wrist
  match::SensingConfig sensing;  // absent: the engine's default, cameras at 200 Hz
};
MatchRequest decode_match_request(const api::json& request);

// docs/api.md TrainingRequest. FieldError "request", "drill…" (api::decode_drill), "strategy",
// "seed", "preset", "robot…", "sensing", "camera…", or an unknown member.
struct TrainingRequest {
  api::json drill_value;  // as sent (the store keeps it)
  match::Drill drill;
  std::string strategy;
  std::optional<api::json> params;
  std::optional<std::uint64_t> seed;
  std::string preset = "default";
  api::RobotChoice robot = api::named_robot(api::kMatchRobot);  // absent: the wrist
  match::SensingConfig sensing;  // as MatchRequest's
};
TrainingRequest decode_training_request(const api::json& request);

// The WebSocket set_strategy payload {"strategy", "params"?}. FieldError "payload" (not an
// object), "payload.strategy", or "payload.<unknown member>"; make_strategy(…, "payload.")
// checks the parameters.
struct StrategyChange {
  std::string strategy;
  std::optional<api::json> params;
};
StrategyChange decode_strategy_change(const api::json& payload);

}  // namespace pingpong::service
