// The robot's return rate against each simulated opponent profile (issue 5's benchmark), one
// table per run. Each shot: the opponent (engine/match/opponent) chooses a shot from its
// repertoire and solves it in the world; the world flies it to its bounce on the robot's half;
// the robot's turn is match::robot_turn in state sensing (the camera's tables are
// bench/eyes_bench's): it observes at the opponent's strike
// (predicts the bounce, plans, starts moving) and again at the bounce (replans from the moving
// racket, or carries on), default preset with and without compensation; world::execute_strike
// plays the strike with actuator error in
// a world whose coefficients vary ±3% per profile run. A return counts when the struck ball lands
// on the opponent's half. Usage: rally_bench [--shots N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "engine/match/opponent.hpp"
#include "engine/match/robot_turn.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/planner/strike_planner.hpp"
#include "engine/robot/actuator.hpp"
#include "engine/world/world.hpp"

using namespace pingpong;
using physics::Vec3;
using planner::Vec2;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The strategy of this bench: one target per shot, drawn by the bench.
class FixedTarget : public match::ShotChooser {
 public:
  explicit FixedTarget(const Vec2& target) : target_(target) {}
  match::ShotIntent choose(const match::RallyContext&, Rng&) const override {
    match::ShotIntent intent;
    intent.target = target_;
    return intent;
  }

 private:
  Vec2 target_;
};

struct Tally {
  int shots = 0, returned = 0, missed = 0, infeasible = 0, net = 0;
  std::vector<double> error, plan_us;
};

}  // namespace

int main(int argc, char** argv) {
  int shots = 200;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--shots") && i + 1 < argc) shots = std::atoi(argv[++i]);
  }
  const physics::TableParams table;
  const planner::StrikeModel model;
  world::SensorNoise sensor;
  sensor.position = 0.002;
  sensor.velocity = 0.05;
  sensor.spin = 5.0;
  robot::ActuatorErrorModel actuator;
  actuator.timing = 0.002;
  actuator.velocity = Vec3::Constant(0.05);
  actuator.position = Vec3::Constant(0.005);
  std::printf("rally_bench: %d opponent shots per profile, world coefficients varied ±3%% per "
              "profile run, sensor sd 2 mm / 0.05 m/s / 5 rad/s, actuator sd 2 ms / 0.05 m/s / "
              "5 mm; the robot's target uniform on the opponent's half within 15 cm of the "
              "edges and 30 cm of the net\n\n", shots);
  std::printf("| opponent | planner | shots reaching the robot | robot returns | misses | net | "
              "no feasible strike | median landing error | median time of the turn |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  const match::OpponentProfile profiles[] = {match::beginner(), match::intermediate(),
                                             match::advanced()};
  for (const auto& profile : profiles) {
    for (const bool compensate : {false, true}) {
      Rng rng(2026 + static_cast<std::uint64_t>(&profile - profiles));
      world::WorldCoefficients nominal;
      const world::WorldCoefficients truth = world::vary(nominal, rng, 0.03);
      Tally t;
      for (int i = 0; i < shots; ++i) {
        const match::ShotAim aim = match::choose_shot(profile, rng, table);
        const Vec3 hit = profile.stance + Vec3(rng.uniform(-0.3, 0.3), 0.0, 0.0);
        const auto shot = match::solve_shot(truth.flight, table, hit, aim);
        if (!shot) continue;
        // The true flight to the bounce on the robot's half.
        physics::SimulationParams sim;
        sim.model = physics::FlightModelKind::kWorld;
        sim.world = truth.flight;
        sim.table_contact = truth.table;
        sim.duration = 3.0;
        const auto traj = physics::simulate(*shot, sim);
        if (traj.events.empty() || traj.events[0].type != physics::TrajectoryEvent::Type::kBounce ||
            traj.events[0].side != physics::Side::kRobot || !traj.events[0].on_table) {
          continue;  // the opponent's error: not a ball for the robot
        }
        ++t.shots;
        // The robot's turn as in a match: two observations (match::robot_turn).
        const Vec2 target(rng.uniform(-table.half_width() + 0.15, table.half_width() - 0.15),
                          rng.uniform(0.3, table.half_length() - 0.15));
        match::RobotTurnConfig turn_config;
        turn_config.truth = truth;
        turn_config.sensing.mode = match::Sensing::kState;  // this table: the two observations
        turn_config.sensing.state = sensor;
        turn_config.actuator = actuator;
        turn_config.model = model;
        turn_config.planner = planner::preset_options(planner::Preset::kDefault);
        turn_config.planner.seed = 1 + static_cast<std::uint64_t>(i);
        turn_config.planner.compensate = compensate;
        match::RallyContext context;
        context.opponent_position = hit;
        const auto t0 = std::chrono::steady_clock::now();
        const match::RobotTurn turn =
            match::robot_turn(turn_config, match::IncomingFlight{traj, sim, 0}, context,
                              FixedTarget(target), match::TurnStreams{rng, rng, rng, rng});
        const auto t1 = std::chrono::steady_clock::now();
        t.plan_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        if (!turn.executed) {
          ++t.infeasible;
          continue;
        }
        const world::ExecutedStrike& e = turn.result;
        if (!e.hit) {
          ++t.missed;
          continue;
        }
        if (e.hit_net) ++t.net;
        if (e.landed) t.error.push_back((e.landing - target).norm());
        if (e.landed && e.on_opponent_half) ++t.returned;
      }
      std::printf("| %s | %s | %d | %.1f%% | %.1f%% | %.1f%% | %.1f%% | %.1f mm | %.0f us |\n",
                  profile.name.c_str(), compensate ? "compensated" : "linear", t.shots,
                  100.0 * t.returned / std::max(t.shots, 1), 100.0 * t.missed / std::max(t.shots, 1),
                  100.0 * t.net / std::max(t.shots, 1), 100.0 * t.infeasible / std::max(t.shots, 1),
                  1000.0 * median(t.error), median(t.plan_us));
    }
  }
  return 0;
}
