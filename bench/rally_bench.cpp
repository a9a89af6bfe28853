// The robot's return rate against each simulated opponent profile (issue 5's benchmark), one
// table per run. Each shot: the opponent (engine/match/opponent) chooses a shot from its
// repertoire and solves it in the world; the world flies it to its bounce on the robot's half;
// the robot observes that state with sensor noise, plans (default preset, with and without
// compensation) from the racket at rest at the ready pose, the lead time being the flight from the
// opponent's racket to the bounce; world::execute_strike plays the strike with actuator error in
// a world whose coefficients vary ±3% per profile run. A return counts when the struck ball lands
// on the opponent's half. Usage: rally_bench [--shots N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "engine/match/opponent.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/planner/strike_planner.hpp"
#include "engine/robot/actuator.hpp"
#include "engine/world/world.hpp"

using namespace pingpong;
using physics::Vec3;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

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
              "no feasible strike | median landing error | median plan time |\n");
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
        const physics::BallState truth_t0 = traj.events[0].state;
        planner::PlanRequest req;
        req.ball = world::observe(truth_t0, sensor, rng);
        req.target = {rng.uniform(-table.half_width() + 0.15, table.half_width() - 0.15),
                      rng.uniform(0.3, table.half_length() - 0.15)};
        req.options = planner::preset_options(planner::Preset::kDefault);
        req.options.seed = 1 + static_cast<std::uint64_t>(i);
        req.options.compensate = compensate;
        planner::RobotStart start;
        start.racket.position = model.robot.ready;
        start.lead_time = traj.events[0].time;
        req.robot = start;
        const auto t0 = std::chrono::steady_clock::now();
        const planner::StrikePlan plan = planner::plan_strike(model, req);
        const auto t1 = std::chrono::steady_clock::now();
        t.plan_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        if (!plan.feasible) {
          ++t.infeasible;
          continue;
        }
        robot::Strike s;
        s.time = plan.strike[0];
        s.position = plan.compensation && plan.compensation->world.lands
                         ? plan.compensation->world.before.position
                         : plan.outcome.before.position;
        s.velocity = Vec3(plan.strike[1], plan.strike[2], plan.strike[3]);
        const robot::Strike executed = robot::apply(actuator, rng, s);
        const auto e = world::execute_strike(truth, truth_t0, executed, table);
        if (!e.hit) {
          ++t.missed;
          continue;
        }
        if (e.hit_net) ++t.net;
        if (e.landed) t.error.push_back((e.landing - req.target).norm());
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
