// `plan`: decode a strike-planning request, plan, encode the answer (CLI and POST /api/plan).
#pragma once

#include "engine/planner/strike_planner.hpp"
#include "server/api/json_util.hpp"
#include "server/api/robot_api.hpp"

namespace pingpong::api {

struct PlanJob {
  planner::PlanRequest request;
  planner::Preset preset = planner::Preset::kDefault;
  RobotChoice robot = named_robot(kPlanRobot);  // the request's "robot" (default: the paper's)
};

inline constexpr double kMaxObjectiveWeight = 100.0;
// An objective's "goal" and a request's "preset" (the planner's and the match's), as decoded and
// as the OpenAPI document's enums.
inline constexpr std::string_view kObjectiveGoals[] = {"max", "min"};
inline constexpr std::string_view kPresets[] = {"default", "paper"};
inline constexpr long kMaxPlannerEvaluations = 10'000'000;  // swarm × (iterations + 1)

// One objective term {"quantity", "goal"?, "weight"}; FieldErrors under `field`
// ("objectives[2].weight"). Shared by the plan request, the coach's objectives and matches.
planner::Objective decode_objective(const json& value, const std::string& field);
// [Objective, …] as {"quantity", "goal", "weight"}: what decode_objective reads back. The plan
// answer, the events, the store's rows and the coach's settings all encode objectives with it.
json encode_objectives(const std::vector<planner::Objective>& objectives);

PlanJob decode_plan(const json& request);
// Plans with `model` given the job's robot (planner::with_robot) and encodes; `elapsed_us` is
// the wall time of the planning alone.
json run_plan(const PlanJob& job, const planner::StrikeModel& model = {});
json encode_plan(const PlanJob& job, const planner::StrikePlan& plan, double elapsed_us);

}  // namespace pingpong::api
