// One robot turn in the world (issues 5–6): two observations of the incoming ball (just after the
// sender's strike, then just after the bounce), the strategy's intent (plus coach objectives),
// the plans, and the strike executed with actuator error in the world. Shared by the match engine
// and training drills.
#pragma once

#include <functional>
#include <optional>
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


// The robot observes an incoming ball twice (issue 5). First just after the sender's strike: it
// predicts the bounce on its half (on the world model at nominal coefficients when the planner
// compensates, else on its linear model), the strategy chooses the intent from that prediction,
// and it plans from the racket at rest at the ready pose with the flight to the predicted bounce
// as lead time; the racket starts moving. Then just after the real bounce: it observes the ball
// again and replans from the fresh observation, from the racket's state on its first motion
// then, starting from the first strike. If the replan finds nothing, the robot carries on with
// the first strike (it is already on its way); if the first plan found nothing either, the racket
// has waited at the ready pose and only the replan can help. Two observations: 18 normals.
struct TwoObservations {
  physics::BallState launch_observed;   // just after the sender's strike
  bool predicted = false;               // a bounce on the robot's half is predicted
  physics::BallState predicted_bounce;  // its predicted post-bounce state
  double predicted_time = 0.0;          // the predicted bounce, after the sender's strike [s]
  planner::StrikePlan first;            // planned from the prediction
  physics::BallState bounce_observed;   // the second observation, just after the real bounce
  robot::RacketState racket_at_bounce;  // where the first motion has the racket then
  planner::StrikePlan replan;           // from the fresh observation
  // What the racket does, in the real bounce's frame (time after it): the replan's strike, or
  // the first one carried on. Empty when neither plan is feasible.
  std::optional<robot::Strike> strike;
  const planner::StrikePlan* used = nullptr;  // &replan or &first (or null)
};

struct RobotTurn {
  ShotIntent intent;            // what the strategy asked for (coach terms included)
  TwoObservations seen;         // the observations and plans
  bool executed = false;        // a feasible plan was played
  world::ExecutedStrike strike; // what the world made of it (when executed)
  bool returned = false;        // the struck ball landed on the opponent's half
  double error = 0.0;           // landing distance from the intent's target, when it landed [m]
};

// `launch_truth`: the ball just after the sender's strike; `bounce_index`: which table bounce of
// its flight is the one on the robot's half (1 for a serve, 0 otherwise); `bounce_truth`,
// `bounce_time`: the real post-bounce state and its time after the strike. `choose` turns the
// predicted (or, without a prediction, the second observed) post-bounce state into the intent.
// The result refers to itself (`used`): keep it where it is.
void plan_two_observations(const planner::StrikeModel& model, planner::PlannerOptions options,
                           const world::SensorNoise& sensor, Rng& sensor_rng,
                           const physics::BallState& launch_truth, int bounce_index,
                           const physics::BallState& bounce_truth, double bounce_time,
                           const std::function<ShotIntent(const physics::BallState&)>& choose,
                           ShotIntent* intent, TwoObservations* out);

// One robot turn: the two observations and plans above, then the strike executed with actuator
// error in the world. Draws: 18 sensor normals, the strategy's draws, 7 actuator normals when a
// strike is executed.
RobotTurn robot_turn(const RobotTurnConfig& config, const physics::BallState& launch_truth,
                     int bounce_index, const physics::BallState& true_after_bounce,
                     double bounce_time, const RallyContext& context, const ShotChooser& strategy,
                     Rng& rng);

}  // namespace pingpong::match
