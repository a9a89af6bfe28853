// Robot motion latency (engine/robot/motion.hpp): check_strike, the feasibility check the PSO
// calls for every candidate strike, on a seeded mix of strikes (feasible and refused for every
// reason) and on feasible strikes only (the longest path: every axis solved to the end); then
// plan_motion and sample_motion, which run once per plan.
// Usage: robot_bench [Google Benchmark flags, e.g. --benchmark_repetitions=5]
#include <cstddef>
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/core/random.hpp"
#include "engine/robot/motion.hpp"

namespace {

using namespace pingpong;
using namespace pingpong::robot;

struct Case {
  RacketState now;
  double lead = 0.0, T = 0.0;
  Vec3 position, velocity;
};

// 4096 strikes in the workspace, racket at the ready pose or moving, T over the usual window.
std::vector<Case> make_cases(bool feasible_only) {
  const RobotModel model;
  Rng rng(2024);
  std::vector<Case> cases;
  while (cases.size() < 4096) {
    Case c;
    const Workspace& ws = model.workspace;
    c.now.position = model.ready;
    if (rng.uniform01() < 0.5) {
      for (int i = 0; i < 3; ++i) {
        c.now.position[i] = rng.uniform(ws.lower[i], ws.upper[i]);
        c.now.velocity[i] = rng.uniform(-2.0, 2.0);
      }
    }
    for (int i = 0; i < 3; ++i) {
      c.position[i] = rng.uniform(ws.lower[i], ws.upper[i]);
      c.velocity[i] = rng.uniform(-4.0, 4.0);
    }
    c.lead = rng.uniform(0.0, 0.2);
    c.T = rng.uniform(0.1, 0.8);
    if (feasible_only &&
        !check_strike(model, c.now, c.lead, c.T, c.position, c.velocity).feasible) {
      continue;
    }
    cases.push_back(c);
  }
  return cases;
}

void run_check(benchmark::State& state, bool feasible_only) {
  const RobotModel model;
  const std::vector<Case> cases = make_cases(feasible_only);
  std::size_t i = 0;
  long feasible = 0;
  for (auto _ : state) {
    const Case& c = cases[i];
    i = (i + 1) & (cases.size() - 1);
    const Feasibility f = check_strike(model, c.now, c.lead, c.T, c.position, c.velocity);
    benchmark::DoNotOptimize(f);
    feasible += f.feasible;
  }
  state.counters["feasible_share"] =
      benchmark::Counter(static_cast<double>(feasible), benchmark::Counter::kAvgIterations);
}

void BM_CheckStrike_Mix(benchmark::State& state) { run_check(state, false); }
void BM_CheckStrike_Feasible(benchmark::State& state) { run_check(state, true); }

void BM_PlanMotion(benchmark::State& state) {
  const RobotModel model;
  const std::vector<Case> cases = make_cases(true);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cases[i];
    i = (i + 1) & (cases.size() - 1);
    MotionPlan plan = plan_motion(model, c.now, c.lead, c.T, c.position, c.velocity);
    benchmark::DoNotOptimize(plan);
  }
}

void BM_SampleMotion(benchmark::State& state) {
  const RobotModel model;
  const std::vector<Case> cases = make_cases(true);
  std::vector<Motion> motions;
  for (const Case& c : cases) {
    motions.push_back(plan_motion(model, c.now, c.lead, c.T, c.position, c.velocity).motion);
  }
  std::size_t i = 0;
  long samples = 0;
  for (auto _ : state) {
    MotionSamples s = sample_motion(motions[i]);
    i = (i + 1) & (motions.size() - 1);
    samples += static_cast<long>(s.times.size());
    benchmark::DoNotOptimize(s);
  }
  state.counters["samples"] =
      benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kAvgIterations);
}

BENCHMARK(BM_CheckStrike_Mix);
BENCHMARK(BM_CheckStrike_Feasible);
BENCHMARK(BM_PlanMotion);
BENCHMARK(BM_SampleMotion);

}  // namespace

BENCHMARK_MAIN();
