#include "engine/match/drill.hpp"

#include <algorithm>
#include <cmath>

#include "engine/physics/simulator.hpp"

namespace pingpong::match {
namespace {

Vec3 spin_of(SpinKind kind, double amount) {
  switch (kind) {
    case SpinKind::kTopspin:
    case SpinKind::kFlat:
      return Vec3(amount, 0.0, 0.0);
    case SpinKind::kBackspin:
      return Vec3(-amount, 0.0, 0.0);
    case SpinKind::kSidespin:
      return Vec3(0.0, 0.0, amount);
  }
  return Vec3::Zero();
}

}  // namespace

std::string validate(const Drill& drill) {
  const physics::TableParams table;
  if (drill.balls.empty()) return "balls: at least one ball is needed";
  if (drill.balls.size() > 200) return "balls: at most 200 programmed balls";
  if (!(drill.feeder.y() > table.half_length())) {
    return "feeder: must be behind the opponent's end line (y > 1.37)";
  }
  int total = 0;
  for (std::size_t i = 0; i < drill.balls.size(); ++i) {
    const DrillBall& b = drill.balls[i];
    const std::string at = "balls[" + std::to_string(i) + "].";
    if (!(b.placement.y() < 0.0)) return at + "placement: must be on the robot's half (y < 0)";
    if (!(b.speed > 0.5 && b.speed < 30.0)) return at + "speed: must be within (0.5, 30) m/s";
    if (b.repeat < 1 || b.repeat > 1000) return at + "repeat: must be within [1, 1000]";
    if (!(b.interval >= 0.5 && b.interval <= 60.0)) {
      return at + "interval: must be within [0.5, 60] s";
    }
    if (!(b.placement_spread.minCoeff() >= 0.0) || !(b.speed_spread >= 0.0) ||
        !(b.spin_spread >= 0.0)) {
      return at + "spread: standard deviations must be ≥ 0";
    }
    if (!(std::abs(b.spin_amount) <= 500.0)) return at + "spin_amount: at most 500 rad/s";
    total += b.repeat;
  }
  if (total > 5000) return "balls: at most 5000 fed balls in a session";
  return "";
}

DrillResult run_drill(const DrillConfig& config, const ShotChooser& strategy) {
  DrillResult result;
  // Independent streams: the session's world, the feeder, and the robot's turn's four (sensing,
  // strategy, actuator, planner), as a match has them.
  Rng world_rng(config.seed ^ 0xa0761d6478bd642fULL);
  Rng feed_rng(config.seed ^ 0xe7037ed1a0b428dbULL);
  Rng sensor_rng(config.seed ^ 0x8ebc6af09c88c6e3ULL);
  Rng strategy_rng(config.seed ^ 0x589965cc75374cc3ULL);
  Rng actuator_rng(config.seed ^ 0x1d8e4e27c47d124fULL);
  Rng planner_rng(config.seed ^ 0xd3a2646cab3487e3ULL);
  const TurnStreams streams{sensor_rng, strategy_rng, actuator_rng, planner_rng};
  std::vector<EstimateError> estimate_errors;
  RobotTurnConfig turn_config = config.robot;
  turn_config.truth = world::vary(config.robot.truth, world_rng, config.world_variation);
  const physics::TableParams& table = config.robot.model.table;
  physics::SimulationParams sim;
  sim.model = physics::FlightModelKind::kWorld;
  sim.world = turn_config.truth.flight;
  sim.table_contact = turn_config.truth.table;
  sim.duration = 3.0;
  std::vector<double> errors;
  double clock = 0.0;
  int index = 0;
  for (std::size_t b = 0; b < config.drill.balls.size(); ++b) {
    const DrillBall& ball = config.drill.balls[b];
    for (int k = 0; k < ball.repeat; ++k, ++index) {
      DrillRecord rec;
      rec.index = index;
      rec.ball = static_cast<int>(b);
      rec.repetition = k;
      rec.time = clock;
      clock += ball.interval;
      rec.aim.bounce_point = ball.placement + Vec2(feed_rng.normal(0.0, ball.placement_spread.x()),
                                                   feed_rng.normal(0.0, ball.placement_spread.y()));
      rec.aim.bounce_point.y() = std::min(rec.aim.bounce_point.y(), -0.01);
      rec.aim.speed = std::max(0.5, ball.speed + feed_rng.normal(0.0, ball.speed_spread));
      rec.aim.spin = spin_of(ball.spin, ball.spin_amount + feed_rng.normal(0.0, ball.spin_spread));
      const auto shot = solve_shot(turn_config.truth.flight, table, config.drill.feeder, rec.aim);
      if (shot) {
        const auto traj = physics::simulate(*shot, sim);
        if (!traj.events.empty() && traj.events[0].type == physics::TrajectoryEvent::Type::kBounce &&
            traj.events[0].on_table && traj.events[0].side == physics::Side::kRobot) {
          rec.fed = true;
          RallyContext context;
          context.opponent_position = config.drill.feeder;
          context.rally_index = index;
          const RobotTurn turn = robot_turn(turn_config, IncomingFlight{traj, sim, 0}, context,
                                            strategy, streams);
          rec.feasible = turn.feasible;
          if (turn.feasible) rec.racket_angles = turn.strike.angles;
          rec.reason = rec.feasible ? "" : turn.plan.reason;
          rec.target = turn.intent.target;
          rec.plan_evaluations = static_cast<double>(turn.evaluations);
          rec.frames = turn.frames;
          rec.plans = turn.plans;
          rec.estimate_error = turn.error;
          if (turn.error) estimate_errors.push_back(*turn.error);
          rec.hit = turn.executed && turn.result.hit;
          rec.returned = turn.returned;
          if (rec.hit && turn.result.landed) {
            rec.landed = true;
            rec.landing = turn.result.landing;
            rec.error = turn.error_to_target;
            errors.push_back(rec.error);
          }
          if (!rec.feasible) {
            // reason already set
          } else if (!rec.hit) {
            rec.reason = std::string("miss: ") + world::to_string(turn.result.miss);
          } else if (turn.result.hit_net) {
            rec.reason = "net";
          } else if (!rec.returned) {
            rec.reason = "out";
          }
        } else {
          rec.reason = "the feeder's ball did not bounce on the robot's half";
        }
      } else {
        rec.reason = "the feeder could not play this ball";
      }
      if (rec.fed) ++result.fed;
      if (rec.returned) {
        ++result.returned;
        const double u = (rec.landing.x() + table.half_width()) / table.width;
        const double v = rec.landing.y() / table.half_length();
        const int col = std::clamp(static_cast<int>(u * kMapColumns), 0, kMapColumns - 1);
        const int row = std::clamp(static_cast<int>(v * kMapRows), 0, kMapRows - 1);
        ++result.landing_map[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)];
      }
      result.records.push_back(std::move(rec));
    }
  }
  result.return_rate = result.fed ? static_cast<double>(result.returned) / result.fed : 0.0;
  if (!errors.empty()) {
    double sum = 0.0;
    for (double e : errors) sum += e;
    result.mean_error = sum / static_cast<double>(errors.size());
    result.median_error = quantile(errors, 0.5);
    result.p90_error = quantile(errors, 0.9);
  }
  result.median_estimate_error = median_error(estimate_errors);
  return result;
}

}  // namespace pingpong::match
