// Strikes executed in the world (engine/world/world.hpp, issue 5): landing error against the
// target for the linear planner alone and with model-error compensation, in the nominal world
// and in worlds whose coefficients vary by ±3 % (one seeded draw per ball), without noise and
// with the default sensor and actuator noise. One markdown table per run.
// Usage: world_bench [--balls N]
//
// Per ball of bench::make_reachable_suite(N) whose target was constructed reachable:
// - the planner (default preset, seed 1000 + i) sees the true post-bounce ball, or with noise an
//   observation of it (world::observe); it never sees the world's coefficients;
// - the racket is put where the plan says the ball will be at T: the linear model's ball
//   (plan.outcome.before) without compensation, the world model's (plan.compensation->world
//   .before) with it; velocity and time are the plan's; with noise robot::apply adds the
//   actuator error; the same sensor and actuator draws serve both planners (common numbers);
// - world::execute_strike flies the true ball into that racket in the (nominal or varied) world.
// A ball that is missed, hits the net or does not land counts as an infinite error: it is never
// "within", and the median is over all balls. Plan times: steady_clock around plan_strike,
// single thread; "extra" is the median over balls of (compensated − uncompensated).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "bench/suite.hpp"
#include "engine/robot/actuator.hpp"
#include "engine/world/world.hpp"

using namespace pingpong;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Tally {
  std::vector<double> errors;
  int within2 = 0, within5 = 0, misses = 0, opponent = 0, net = 0, no_plan = 0;
};

void add(Tally* t, bool planned, const world::ExecutedStrike& x, const planner::Vec2& target) {
  if (!planned) {
    ++t->no_plan;
    t->errors.push_back(kInf);
    return;
  }
  if (!x.hit) ++t->misses;
  if (x.hit_net) ++t->net;
  if (x.on_opponent_half) ++t->opponent;
  const double e = x.landed ? (x.landing - target).norm() : kInf;
  t->errors.push_back(e);
  t->within2 += e <= 0.02;
  t->within5 += e <= 0.05;
}

robot::Strike planned_strike(const planner::StrikePlan& plan) {
  robot::Strike s;
  s.time = plan.strike[0];
  s.position = plan.compensation && plan.compensation->world.lands
                   ? plan.compensation->world.before.position
                   : plan.outcome.before.position;
  s.velocity = planner::Vec3(plan.strike[1], plan.strike[2], plan.strike[3]);
  return s;
}

struct NoiseConfig {
  std::string name;
  world::SensorNoise sensor;
  robot::ActuatorErrorModel actuator;
  bool both_planners = true;  // the main table; the breakdown runs the compensated planner only
};

std::string format_mm(double metres) {
  if (metres == kInf) return "—";
  char s[32];
  std::snprintf(s, sizeof s, "%.2f mm", metres * 1e3);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int balls = 300;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--balls") && i + 1 < argc) balls = std::atoi(argv[++i]);
  }
  const planner::StrikeModel model;
  world::WorldCoefficients nominal;
  nominal.flight = model.world;
  nominal.table = physics::kTableContact;
  nominal.racket = model.racket;
  const double fraction = 0.03;
  // The default noise: sensor sd per component; actuator sd per axis.
  const world::SensorNoise sensor{0.002, 0.05, 5.0};
  robot::ActuatorErrorModel actuator;
  actuator.timing = 0.002;
  actuator.velocity = robot::Vec3::Constant(0.05);
  actuator.position = robot::Vec3::Constant(0.005);

  // Configurations: the two of the main table, then each noise source alone (breakdown).
  std::vector<NoiseConfig> configs;
  configs.push_back({"none", {}, {}, true});
  configs.push_back({"default", sensor, actuator, true});
  configs.push_back({"sensor only", sensor, {}, false});
  configs.push_back({"sensor position 2 mm", {sensor.position, 0.0, 0.0}, {}, false});
  configs.push_back({"sensor velocity 0.05 m/s", {0.0, sensor.velocity, 0.0}, {}, false});
  configs.push_back({"sensor spin 5 rad/s", {0.0, 0.0, sensor.spin}, {}, false});
  configs.push_back({"actuator only", {}, actuator, false});
  {
    robot::ActuatorErrorModel a;
    a.timing = actuator.timing;
    configs.push_back({"actuator timing 2 ms", {}, a, false});
    a = {};
    a.velocity = actuator.velocity;
    configs.push_back({"actuator velocity 0.05 m/s", {}, a, false});
    a = {};
    a.position = actuator.position;
    configs.push_back({"actuator position 5 mm", {}, a, false});
  }
  const std::size_t nc = configs.size();

  std::vector<bench::SuiteCase> suite;
  for (const auto& r : bench::make_reachable_suite(balls)) {
    if (r.constructed) suite.push_back(r.c);
  }

  // tally[config][world][compensate]
  // Planners: 0 linear, 1 compensated, 2 compensated + the sensitivity objective (min, weight 1).
  constexpr int kPlanners = 3;
  std::vector<std::array<std::array<Tally, kPlanners>, 2>> tally(nc);
  std::vector<std::array<std::vector<double>, kPlanners>> extra_us(nc);
  std::vector<std::array<std::vector<double>, kPlanners>> plan_us(nc);
  std::vector<std::array<int, kPlanners>> infeasible(nc, {0, 0, 0});
  for (std::size_t i = 0; i < suite.size(); ++i) {
    const auto& c = suite[i];
    Rng world_rng(0x5eed0000ULL + i);
    const world::WorldCoefficients worlds[2] = {nominal, world::vary(nominal, world_rng, fraction)};
    for (std::size_t k = 0; k < nc; ++k) {
      const NoiseConfig& cfg = configs[k];
      // The same draws for every configuration and both planners (common random numbers); a zero
      // deviation leaves its component exact, so "none" is the true ball and the planned strike.
      Rng noise_rng(0x7015e000ULL + i);
      const physics::BallState seen = world::observe(c.ball, cfg.sensor, noise_rng);
      double us[kPlanners] = {0.0, 0.0, 0.0};
      for (int comp = cfg.both_planners ? 0 : 1; comp < (cfg.both_planners ? kPlanners : 2);
           ++comp) {
        planner::PlanRequest request;
        request.ball = seen;
        request.target = c.target;
        request.options.seed = 1000 + i;
        request.options.compensate = comp >= 1;
        if (comp == 2) request.objectives = {{planner::Quantity::kSensitivity, planner::Goal::kMin, 1.0}};
        const auto t0 = std::chrono::steady_clock::now();
        const planner::StrikePlan plan = planner::plan_strike(model, request);
        const auto t1 = std::chrono::steady_clock::now();
        us[comp] = std::chrono::duration<double, std::micro>(t1 - t0).count();
        plan_us[k][comp].push_back(us[comp]);
        infeasible[k][comp] += !plan.feasible;
        Rng actuator_rng = noise_rng;
        const robot::Strike racket = robot::apply(cfg.actuator, actuator_rng, planned_strike(plan));
        for (int w = 0; w < 2; ++w) {
          const world::ExecutedStrike x =
              world::execute_strike(worlds[w], c.ball, racket, model.table);
          add(&tally[k][w][comp], plan.feasible, x, c.target);
        }
      }
      if (cfg.both_planners) {
        for (int comp = 1; comp < kPlanners; ++comp) extra_us[k][comp].push_back(us[comp] - us[0]);
      }
    }
  }

  std::printf(
      "world_bench: %zu balls of bench::make_reachable_suite(%d) with a constructed "
      "reachable target, default preset, single thread\n",
      suite.size(), balls);
  std::printf(
      "worlds: nominal; varied = kd, km, table e, table mu, racket e, racket mu each "
      "x(1 + %.2f N(0,1)), one draw per ball\n",
      fraction);
  std::printf(
      "default noise: sensor sd position %.0f mm, velocity %.2f m/s, spin %.0f rad/s per "
      "component (on the planner's observation); actuator sd timing %.0f ms, velocity "
      "%.2f m/s, position %.0f mm per axis\n",
      sensor.position * 1e3, sensor.velocity, sensor.spin, actuator.timing * 1e3,
      actuator.velocity.x(), actuator.position.x() * 1e3);
  std::printf(
      "infeasible plans (counted as misses of the target, not in 'miss'): linear %d, "
      "compensated %d, with sensitivity %d without noise; %d, %d, %d with the default noise\n\n",
      infeasible[0][0], infeasible[0][1], infeasible[0][2], infeasible[1][0], infeasible[1][1],
      infeasible[1][2]);
  std::printf(
      "| world | noise | planner | median error | within 2 cm | within 5 cm | miss | "
      "net | opponent's half | median plan time | extra plan time |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  const char* world_names[2] = {"nominal", "varied ±3%"};
  const char* planner_names[kPlanners] = {"linear", "compensated",
                                          "compensated + sensitivity"};
  auto pct = [](int count, const Tally& t) {
    return 100.0 * count / static_cast<double>(t.errors.size());
  };
  for (int w = 0; w < 2; ++w) {
    for (std::size_t k = 0; k < 2; ++k) {
      for (int comp = 0; comp < kPlanners; ++comp) {
        const Tally& t = tally[k][w][comp];
        char extra_s[32] = "";
        if (comp) std::snprintf(extra_s, sizeof extra_s, "%.0f µs", median(extra_us[k][comp]));
        std::printf(
            "| %s | %s | %s | %s | %.1f%% | %.1f%% | %.1f%% | %.1f%% | %.1f%% | %.0f µs | "
            "%s |\n",
            world_names[w], configs[k].name.c_str(), planner_names[comp],
            format_mm(median(t.errors)).c_str(), pct(t.within2, t), pct(t.within5, t),
            pct(t.misses, t), pct(t.net, t), pct(t.opponent, t), median(plan_us[k][comp]), extra_s);
      }
    }
  }
  std::printf("\nNoise sources one at a time (compensated planner):\n\n");
  std::printf(
      "| noise | world | median error | within 2 cm | within 5 cm | miss | "
      "opponent's half |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (std::size_t k = 0; k < nc; ++k) {
    for (int w = 0; w < 2; ++w) {
      const Tally& t = tally[k][w][1];
      std::printf("| %s | %s | %s | %.1f%% | %.1f%% | %.1f%% | %.1f%% |\n", configs[k].name.c_str(),
                  world_names[w], format_mm(median(t.errors)).c_str(), pct(t.within2, t),
                  pct(t.within5, t), pct(t.misses, t), pct(t.opponent, t));
    }
  }
  return 0;
}
