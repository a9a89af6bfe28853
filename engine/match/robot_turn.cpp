#include "engine/match/robot_turn.hpp"

#include <algorithm>

#include "engine/physics/simulator.hpp"

namespace pingpong::match {

namespace {

robot::Strike strike_of(const planner::StrikePlan& plan, double time_shift) {
  robot::Strike s;
  s.time = plan.strike[0] + time_shift;
  s.position = plan.compensation && plan.compensation->world.lands
                   ? plan.compensation->world.before.position
                   : plan.outcome.before.position;
  s.velocity = planner::strike_velocity(plan.strike);
  s.angles = planner::strike_angles(plan.strike);
  return s;
}

}  // namespace

void plan_two_observations(const planner::StrikeModel& model, planner::PlannerOptions options,
                           const world::SensorNoise& sensor, Rng& sensor_rng,
                           const physics::BallState& launch_truth, int bounce_index,
                           const physics::BallState& bounce_truth, double bounce_time,
                           const std::function<ShotIntent(const physics::BallState&)>& choose,
                           ShotIntent* intent, TwoObservations* out) {
  out->launch_observed = world::observe(launch_truth, sensor, sensor_rng);
  physics::SimulationParams sim;
  if (options.compensate) {
    sim.model = physics::FlightModelKind::kWorld;  // the world at nominal coefficients
    sim.world = model.world;
  } else {
    sim.model = physics::FlightModelKind::kPlanner;
    sim.linear = model.flight;
  }
  sim.table = model.table;
  sim.duration = 3.0;
  const physics::Trajectory predicted = physics::simulate(out->launch_observed, sim);
  const auto index = static_cast<std::size_t>(std::max(bounce_index, 0));
  if (predicted.events.size() > index) {
    const auto& e = predicted.events[index];
    out->predicted = e.type == physics::TrajectoryEvent::Type::kBounce && e.on_table &&
                     e.side == physics::Side::kRobot;
    if (out->predicted) {
      out->predicted_bounce = e.state;
      out->predicted_time = e.time;
    }
  }
  out->bounce_observed = world::observe(bounce_truth, sensor, sensor_rng);
  *intent = choose(out->predicted ? out->predicted_bounce : out->bounce_observed);

  planner::PlanRequest request;
  request.target = intent->target;
  request.objectives = intent->objectives;
  request.options = options;
  out->racket_at_bounce.position = model.robot.ready;
  out->racket_at_bounce.velocity = physics::Vec3::Zero();
  if (out->predicted) {
    request.ball = out->predicted_bounce;
    planner::RobotStart start;
    start.racket = out->racket_at_bounce;
    start.lead_time = out->predicted_time;
    request.robot = start;
    out->first = planner::plan_strike(model, request);
    if (out->first.feasible && out->first.motion) {
      out->first.motion->state_at(bounce_time, &out->racket_at_bounce.position,
                                  &out->racket_at_bounce.velocity, nullptr);
      // The wrist's move is short (≤ 0.1 s for 30°) and starts at once, so by the bounce it is
      // almost always at rest at the first strike's angles, which the replan assumes.
      out->first.motion->angles_at(bounce_time, &out->racket_at_bounce.angles, nullptr);
    }
  }
  request.ball = out->bounce_observed;
  if (out->first.feasible) {
    // The first strike, its time moved into the real bounce's frame.
    planner::StrikeVector warm = out->first.strike;
    warm[0] += out->predicted_time - bounce_time;
    request.warm_start = warm;
  }
  planner::RobotStart now;
  now.racket = out->racket_at_bounce;
  now.lead_time = 0.0;
  request.robot = now;
  out->replan = planner::plan_strike(model, request);
  if (out->replan.feasible) {
    out->strike = strike_of(out->replan, 0.0);
    out->used = &out->replan;
  } else if (out->first.feasible) {
    // Carry on with the first strike: its time was counted from the predicted bounce.
    out->strike = strike_of(out->first, out->predicted_time - bounce_time);
    out->used = &out->first;
  }
}

RobotTurn robot_turn(const RobotTurnConfig& config, const physics::BallState& launch_truth,
                     int bounce_index, const physics::BallState& true_after_bounce,
                     double bounce_time, const RallyContext& context, const ShotChooser& strategy,
                     Rng& rng) {
  RobotTurn turn;
  plan_two_observations(
      config.model, config.planner, config.sensor, rng, launch_truth, bounce_index,
      true_after_bounce, bounce_time,
      [&](const physics::BallState& incoming) {
        RallyContext seen = context;
        seen.incoming = incoming;
        ShotIntent intent = strategy.choose(seen, rng);
        for (const auto& term : config.coach_objectives) {
          if (intent.objectives.size() >= planner::kMaxObjectives) break;
          intent.objectives.push_back(term);
        }
        return intent;
      },
      &turn.intent, &turn.seen);
  if (!turn.seen.strike) return turn;
  const robot::Strike actual = robot::apply(
      robot::with_wrist_errors(config.actuator, config.model.robot), rng, *turn.seen.strike);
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
