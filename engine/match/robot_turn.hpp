// One robot turn in the world (issues 5–6): the true ball just after its bounce on the robot's
// half → observed with sensor noise → the strategy's intent (plus coach objectives) → the plan
// (the racket at rest at the ready pose, `lead_time` before the bounce) → the strike executed
// with actuator error in the world. Shared by training drills and benchmarks.
#pragma once

#include <vector>

#include "engine/match/intent.hpp"
#include "engine/planner/strike_planner.hpp"
#include "engine/robot/actuator.hpp"
#include "engine/world/world.hpp"

namespace pingpong::match {

struct RobotTurnConfig {
  world::WorldCoefficients truth;      // the world's real coefficients (the robot never reads them)
  world::SensorNoise sensor;           // on the robot's observation of the bounced ball
  robot::ActuatorErrorModel actuator;  // on the executed strike
  planner::StrikeModel model;          // what the robot believes
  planner::PlannerOptions planner = planner::preset_options(planner::Preset::kDefault);
  std::vector<planner::Objective> coach_objectives;  // layered on the strategy's terms
};

struct RobotTurn {
  physics::BallState observed;  // what the robot saw
  ShotIntent intent;            // what the strategy asked for (coach terms included)
  planner::StrikePlan plan;
  bool executed = false;        // a feasible plan was played
  world::ExecutedStrike strike; // what the world made of it (when executed)
  bool returned = false;        // the struck ball landed on the opponent's half
  double error = 0.0;           // landing distance from the intent's target, when it landed [m]
};

// Draws, in order: the observation (9 normals), the strategy's draws, the actuator error
// (7 normals when a strike is executed).
RobotTurn robot_turn(const RobotTurnConfig& config, const physics::BallState& true_after_bounce,
                     double lead_time, const RallyContext& context, const ShotChooser& strategy,
                     Rng& rng);

}  // namespace pingpong::match
