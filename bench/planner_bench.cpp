// Planner latency and accuracy on the seeded suite (bench/suite.hpp), one table per run.
// Usage: planner_bench [--balls N] [--quick]
// Every figure is measured in this run on this machine: medians of per-plan wall times
// (steady_clock around plan_strike, single thread), shares over the suite's balls.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench/suite.hpp"

using namespace pingpong;
using planner::InfeasiblePolicy;
using planner::PlannerOptions;

namespace {

struct Config {
  std::string name;
  PlannerOptions options;
};

struct Row {
  std::string name;
  int swarm = 0, iterations = 0;
  double median_evals = 0, median_us = 0, p90_us = 0;
  double within_1cm = 0, within_5cm = 0, median_error_cm = 0, infeasible = 0;
  int feasible = 0, total = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

Row run(const Config& c, const std::vector<bench::SuiteCase>& suite,
        std::vector<bool>* feasible_out = nullptr) {
  const planner::StrikeModel model;
  Row row;
  row.name = c.name;
  row.swarm = c.options.swarm;
  row.iterations = c.options.iterations;
  std::vector<double> us, errors, evals;
  int in1 = 0, in5 = 0;
  if (feasible_out) feasible_out->assign(suite.size(), false);
  for (std::size_t i = 0; i < suite.size(); ++i) {
    planner::PlanRequest req;
    req.ball = suite[i].ball;
    req.target = suite[i].target;
    req.options = c.options;
    req.options.seed = 1000 + i;
    const auto t0 = std::chrono::steady_clock::now();
    const planner::StrikePlan plan = planner::plan_strike(model, req);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    evals.push_back(static_cast<double>(plan.evaluations));
    ++row.total;
    if (!plan.feasible) continue;
    if (feasible_out) (*feasible_out)[i] = true;
    ++row.feasible;
    errors.push_back(plan.outcome.error);
    in1 += plan.outcome.error <= 0.01;
    in5 += plan.outcome.error <= 0.05;
  }
  row.median_us = quantile(us, 0.5);
  row.p90_us = quantile(us, 0.9);
  row.median_evals = quantile(evals, 0.5);
  row.within_1cm = row.feasible ? 100.0 * in1 / row.feasible : 0.0;
  row.within_5cm = row.feasible ? 100.0 * in5 / row.feasible : 0.0;
  row.median_error_cm = 100.0 * quantile(errors, 0.5);
  row.infeasible = 100.0 * (row.total - row.feasible) / row.total;
  return row;
}

PlannerOptions make(int swarm, int iterations, InfeasiblePolicy policy, int refine) {
  PlannerOptions o;
  o.swarm = swarm;
  o.iterations = iterations;
  o.infeasible = policy;
  o.refine_iterations = refine;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  int balls = 1000;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--balls") && i + 1 < argc) balls = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--quick")) quick = true;
  }
  const auto suite = bench::make_suite(balls);
  std::vector<Config> configs = {
      {"paper (10x20, +inf)", planner::preset_options(planner::Preset::kPaper)},
      {"default", planner::preset_options(planner::Preset::kDefault)},
  };
  if (!quick) {
    configs.push_back({"10x20 ranked", make(10, 20, InfeasiblePolicy::kRanked, 0)});
    configs.push_back({"10x20 +inf + GN4", make(10, 20, InfeasiblePolicy::kInfinity, 4)});
    configs.push_back({"10x20 ranked + GN4", make(10, 20, InfeasiblePolicy::kRanked, 4)});
    configs.push_back({"16x25 ranked + GN4", make(16, 25, InfeasiblePolicy::kRanked, 4)});
    configs.push_back({"24x30 ranked", make(24, 30, InfeasiblePolicy::kRanked, 0)});
    configs.push_back({"24x30 ranked + GN4", make(24, 30, InfeasiblePolicy::kRanked, 4)});
    configs.push_back({"40x40 ranked + GN4", make(40, 40, InfeasiblePolicy::kRanked, 4)});
  }
  std::printf("planner_bench: %d seeded balls (bench/suite.hpp), single thread\n\n", balls);
  std::printf("| configuration | swarm x iter | evals (median) | median us | p90 us | "
              "within 1 cm | within 5 cm | median error cm | infeasible |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::vector<bool> default_feasible;
  for (const auto& c : configs) {
    const Row r = run(c, suite, c.name == "default" ? &default_feasible : nullptr);
    std::printf("| %s | %dx%d | %.0f | %.1f | %.1f | %.2f%% | %.2f%% | %.4f | %.1f%% (%d) |\n",
                r.name.c_str(), r.swarm, r.iterations, r.median_evals, r.median_us, r.p90_us,
                r.within_1cm, r.within_5cm, r.median_error_cm, r.infeasible,
                r.total - r.feasible);
  }
  // The balls the default preset calls infeasible, searched far longer.
  std::vector<bench::SuiteCase> hard;
  for (std::size_t i = 0; i < suite.size(); ++i) {
    if (!default_feasible[i]) hard.push_back(suite[i]);
  }
  if (!hard.empty()) {
    const Config longer{"long search 200x300 ranked + GN8",
                        make(200, 300, InfeasiblePolicy::kRanked, 8)};
    const Row r = run(longer, hard);
    std::printf("\nThe %zu balls the default preset found infeasible, searched with %s: "
                "%d feasible (%.1f ms median a plan).\n",
                hard.size(), longer.name.c_str(), r.feasible, r.median_us / 1000.0);
  }
  return 0;
}
