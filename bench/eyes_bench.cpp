// The robot's eyes (issue 16), measured: one program, three tables, one core.
//
//   eyes_bench [--filter] [--matches] [--seeds N] [--shots N]     (no flag: both)
//              [--widened] [--wrist-only]   matches: add the rows with SensingConfig::
//                                           widen_sensitivity; the wrist robot only
//
// --filter: robot turns on the intermediate opponent's shots (its repertoire, solved in a world
//   varied by 3 %, the wrist robot, no actuator error): the estimate's error at the strike (the
//   state it struck from, flown in the nominal world to the strike's time, against the truth),
//   median and p90, for frame rates × σ and both filter kinds; the plans per strike and each
//   plan's wall time (steady_clock around plan_strike), with the frame period beside it.
// --matches: best-of-1 matches, strategies random, corner and spin-heavy, seeds 1..N each, per
//   robot × sensing × opponent: the robot's rally strikes and what became of them (on the
//   opponent's half, missed = the racket missed the ball, out, net, infeasible = no plan), the
//   median velocity error at the strike and the median plans per strike.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/match/match.hpp"
#include "engine/match/opponent.hpp"
#include "engine/match/robot_turn.hpp"
#include "strategies/registry.hpp"

using namespace pingpong;
using physics::Vec3;
using planner::Vec2;

namespace {

double steady() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class FixedTarget : public match::ShotChooser {
 public:
  explicit FixedTarget(Vec2 t) : t_(t) {}
  match::ShotIntent choose(const match::RallyContext&, Rng&) const override {
    match::ShotIntent i;
    i.target = t_;
    return i;
  }

 private:
  Vec2 t_;
};

struct FilterRow {
  std::vector<double> position, velocity, spin, plans, plan_time;
  int turns = 0, committed = 0;
};

FilterRow filter_row(const match::SensingConfig& sensing, int shots) {
  FilterRow row;
  const match::OpponentProfile profile = match::intermediate();
  const physics::TableParams table;
  Rng rng(2026);  // the same shots for every row
  const world::WorldCoefficients truth = world::vary(world::WorldCoefficients{}, rng, 0.03);
  match::RobotTurnConfig config;
  config.truth = truth;
  config.sensing = sensing;
  config.actuator = robot::ActuatorErrorModel{};
  config.model = planner::with_robot(planner::StrikeModel{}, robot::wrist_robot());
  config.planner = match::match_planner_options();
  config.clock = steady;
  physics::SimulationParams sim;
  sim.model = physics::FlightModelKind::kWorld;
  sim.world = truth.flight;
  sim.table_contact = truth.table;
  sim.duration = 3.0;
  for (int i = 0; i < shots; ++i) {
    const match::ShotAim aim = match::choose_shot(profile, rng, table);
    const Vec3 hit = profile.stance + Vec3(rng.uniform(-0.3, 0.3), 0.0, 0.0);
    const Vec2 target(rng.uniform(-0.6, 0.6), rng.uniform(0.3, 1.2));
    const auto shot = match::solve_shot(truth.flight, table, hit, aim);
    if (!shot) continue;
    const auto traj = physics::simulate(*shot, sim);
    if (traj.events.empty() || traj.events[0].type != physics::TrajectoryEvent::Type::kBounce ||
        traj.events[0].side != physics::Side::kRobot || !traj.events[0].on_table) {
      continue;
    }
    Rng sensor(100 + static_cast<std::uint64_t>(i)), strategy(1), actuator(2),
        planner_rng(3 + static_cast<std::uint64_t>(i));
    const match::RobotTurn turn =
        match::robot_turn(config, match::IncomingFlight{traj, sim, 0}, match::RallyContext{},
                          FixedTarget(target), match::TurnStreams{sensor, strategy, actuator,
                                                                  planner_rng});
    ++row.turns;
    row.plans.push_back(turn.plans);
    for (const auto& step : turn.history) row.plan_time.push_back(step.wall_time);
    if (!turn.error) continue;
    ++row.committed;
    row.position.push_back(turn.error->position);
    row.velocity.push_back(turn.error->velocity);
    row.spin.push_back(turn.error->spin);
  }
  return row;
}

struct Outcomes : match::MatchObserver {
  bool serve = false;
  int strikes = 0, on_half = 0;
  std::vector<double> velocity_error, plans;
  void on_strike_planned(const planner::StrikePlan&, const match::ShotIntent&,
                         const match::StrikePlanInfo& info) override {
    serve = info.serve;
    if (serve) return;
    if (info.estimate_error) velocity_error.push_back(info.estimate_error->velocity);
    plans.push_back(info.plans);
  }
  void on_strike_executed(const match::StrikeExecuted& s) override {
    if (serve) return;
    ++strikes;
    if (s.on_opponent_half) ++on_half;
  }
};

}  // namespace

int main(int argc, char** argv) {
  bool filter = false, matches = false, widened = false, wrist_only = false;
  int seeds = 3, shots = 120;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--filter")) filter = true;
    if (!std::strcmp(argv[i], "--matches")) matches = true;
    if (!std::strcmp(argv[i], "--widened")) widened = true;  // add the widened-sensitivity rows
    if (!std::strcmp(argv[i], "--wrist-only")) wrist_only = true;
    if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--shots") && i + 1 < argc) shots = std::atoi(argv[++i]);
  }
  if (!filter && !matches) filter = matches = true;

  if (filter) {
    std::printf("eyes_bench --filter: %d intermediate-opponent shots per row, wrist robot, "
                "match planner options, latency 10 ms; errors at the strike\n\n", shots);
    std::printf("| filter | rate [Hz] | σ [mm] | turns | committed | position med / p90 [mm] | "
                "velocity med / p90 [m/s] | spin med / p90 [rad/s] | plans med / p90 | plan "
                "med / p90 [µs] | frame period [µs] |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    struct Setting {
      perception::FilterKind kind;
      double rate, sigma;
    };
    const Setting settings[] = {
        {perception::FilterKind::kUnscented, 200, 0.002}, {perception::FilterKind::kExtended, 200, 0.002},
        {perception::FilterKind::kUnscented, 100, 0.002}, {perception::FilterKind::kUnscented, 400, 0.002},
        {perception::FilterKind::kUnscented, 200, 0.001}, {perception::FilterKind::kUnscented, 200, 0.005},
        {perception::FilterKind::kUnscented, 200, 0.010}, {perception::FilterKind::kExtended, 200, 0.010},
    };
    for (const Setting& s : settings) {
      match::SensingConfig sensing;
      sensing.filter = s.kind;
      sensing.camera.rate = s.rate;
      sensing.camera.sigma = s.sigma;
      const FilterRow r = filter_row(sensing, shots);
      std::printf("| %s | %.0f | %.0f | %d | %d | %.1f / %.1f | %.3f / %.3f | %.1f / %.1f | %.0f / "
                  "%.0f | %.0f / %.0f | %.0f |\n",
                  s.kind == perception::FilterKind::kUnscented ? "unscented" : "extended", s.rate,
                  1e3 * s.sigma, r.turns, r.committed, 1e3 * match::quantile(r.position, 0.5),
                  1e3 * match::quantile(r.position, 0.9), match::quantile(r.velocity, 0.5),
                  match::quantile(r.velocity, 0.9), match::quantile(r.spin, 0.5),
                  match::quantile(r.spin, 0.9), match::quantile(r.plans, 0.5),
                  match::quantile(r.plans, 0.9), 1e6 * match::quantile(r.plan_time, 0.5),
                  1e6 * match::quantile(r.plan_time, 0.9), 1e6 / s.rate);
    }
    std::printf("\n");
  }

  if (matches) {
    std::printf("eyes_bench --matches: best-of-1, strategies random, corner, spin-heavy, seeds "
                "1..%d each; rally strikes (serves apart)\n\n", seeds);
    std::printf("| robot | sensing | opponent | matches | rally strikes | on the half | missed | "
                "out | net | infeasible (of turns) | velocity error med [m/s] | plans med | s per match "
                "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    const match::OpponentProfile profiles[] = {match::beginner(), match::intermediate(),
                                               match::advanced()};
    for (const char* robot_name : {"wrist", "paper"}) {
      if (wrist_only && std::strcmp(robot_name, "wrist") != 0) continue;
      const robot::RobotModel robot_model =
          std::strcmp(robot_name, "wrist") == 0 ? robot::wrist_robot() : robot::paper_robot();
      for (const int mode : {0, 1, 2}) {  // camera, camera with widened sensitivity, state
        const match::Sensing sensing = mode == 2 ? match::Sensing::kState : match::Sensing::kCamera;
        if (mode == 1 && !widened) continue;
        for (const auto& profile : profiles) {
          Outcomes seen;
          match::RobotLosses losses;
          int played = 0;
          const double t0 = steady();
          for (const char* name : {"random", "corner", "spin-heavy"}) {
            const auto strategy =
                strategies::Registry::global().create(name, nlohmann::json::object());
            for (int s = 1; s <= seeds; ++s) {
              match::MatchConfig config;
              config.robot = robot_model;
              config.opponent = profile;
              config.rules.best_of = 1;
              config.sensing.mode = sensing;
              config.sensing.widen_sensitivity = mode == 1;
              config.seed = static_cast<std::uint64_t>(s);
              const auto summary = match::play_match(config, *strategy, &seen);
              losses.infeasible += summary.robot_losses.infeasible;
              losses.missed += summary.robot_losses.missed;
              losses.out += summary.robot_losses.out;
              losses.net += summary.robot_losses.net;
              ++played;
            }
          }
          const double per_match = (steady() - t0) / std::max(played, 1);
          // Shares of the rally strikes executed; `infeasible` of every rally turn (a turn with
          // no plan executes no strike).
          const int strikes = seen.strikes, turns = seen.strikes + losses.infeasible;
          auto pct = [&](int n) { return 100.0 * n / std::max(strikes, 1); };
          std::printf("| %s | %s | %s | %d | %d | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | "
                      "%.3f | %.0f | %.2f |\n",
                      robot_name, mode == 1 ? "camera, widened" : match::to_string(sensing),
                      profile.name.c_str(), played, strikes,
                      pct(seen.on_half), pct(losses.missed), pct(losses.out), pct(losses.net),
                      100.0 * losses.infeasible / std::max(turns, 1), match::quantile(seen.velocity_error, 0.5),
                      match::quantile(seen.plans, 0.5), per_match);
        }
      }
    }
  }
  return 0;
}
