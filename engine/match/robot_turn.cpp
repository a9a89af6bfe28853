#include "engine/match/robot_turn.hpp"

#include <algorithm>

namespace pingpong::match {

RobotTurn robot_turn(const RobotTurnConfig& config, const physics::BallState& true_after_bounce,
                     double lead_time, const RallyContext& context, const ShotChooser& strategy,
                     Rng& rng) {
  RobotTurn turn;
  turn.observed = world::observe(true_after_bounce, config.sensor, rng);
  RallyContext seen = context;
  seen.incoming = turn.observed;
  turn.intent = strategy.choose(seen, rng);
  for (const auto& term : config.coach_objectives) {
    if (turn.intent.objectives.size() >= planner::kMaxObjectives) break;
    turn.intent.objectives.push_back(term);
  }
  planner::PlanRequest request;
  request.ball = turn.observed;
  request.target = turn.intent.target;
  request.objectives = turn.intent.objectives;
  request.options = config.planner;
  planner::RobotStart start;
  start.racket.position = config.model.robot.ready;
  start.lead_time = std::max(lead_time, 0.0);
  request.robot = start;
  turn.plan = planner::plan_strike(config.model, request);
  if (!turn.plan.feasible) return turn;
  robot::Strike planned;
  planned.time = turn.plan.strike[0];
  planned.position = turn.plan.compensation && turn.plan.compensation->world.lands
                         ? turn.plan.compensation->world.before.position
                         : turn.plan.outcome.before.position;
  planned.velocity = physics::Vec3(turn.plan.strike[1], turn.plan.strike[2], turn.plan.strike[3]);
  const robot::Strike actual = robot::apply(config.actuator, rng, planned);
  turn.executed = true;
  turn.strike =
      world::execute_strike(config.truth, true_after_bounce, actual, config.model.table);
  if (turn.strike.hit && turn.strike.landed) {
    turn.error = (turn.strike.landing - turn.intent.target).norm();
    turn.returned = turn.strike.on_opponent_half;
  }
  return turn;
}

}  // namespace pingpong::match
