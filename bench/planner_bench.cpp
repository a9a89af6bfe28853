// Planner latency and accuracy on the seeded suite (bench/suite.hpp), one table per run.
// Usage: planner_bench [--balls N] [--quick] [--only NAME]
// --only runs the one configuration of that name on the reachable suite (for profiling).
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
  bool robot = false;  // rule 5: the racket at rest at the ready pose, 0.3 s before t = 0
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
    if (c.robot) {
      planner::RobotStart start;
      start.racket.position = model.robot.ready;
      start.lead_time = 0.3;
      req.robot = start;
    }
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

void print_header() {
  std::printf("| configuration | swarm x iter | evals (median) | median us | p90 us | "
              "within 1 cm | within 5 cm | median error cm | infeasible |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
}

void print_row(const Row& r) {
  std::printf("| %s | %dx%d | %.0f | %.1f | %.1f | %.2f%% | %.2f%% | %.4f | %.1f%% (%d) |\n",
              r.name.c_str(), r.swarm, r.iterations, r.median_evals, r.median_us, r.p90_us,
              r.within_1cm, r.within_5cm, r.median_error_cm, r.infeasible, r.total - r.feasible);
}

}  // namespace

int main(int argc, char** argv) {
  int balls = 1000;
  bool quick = false;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--balls") && i + 1 < argc) balls = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    if (!std::strcmp(argv[i], "--only") && i + 1 < argc) only = argv[++i];
  }
  std::vector<Config> configs = {
      {"paper (10x20, +inf)", planner::preset_options(planner::Preset::kPaper)},
      {"default", planner::preset_options(planner::Preset::kDefault)},
  };
  if (!quick) {
    // The default preset's ingredients, added one at a time from the paper's settings.
    PlannerOptions o = planner::preset_options(planner::Preset::kPaper);
    o.infeasible = InfeasiblePolicy::kRanked;
    configs.push_back({"paper + ranked infeasible", o});
    o.require_legal_landing = true;
    configs.push_back({"+ legal landing required", o});
    o.refine_iterations = 4;
    configs.push_back({"+ Gauss-Newton (4 it.)", o});
    o.swarm = 20;
    configs.push_back({"+ swarm 20", o});
    o.inertia = 0.7298;
    o.cognitive = o.social = 1.49618;
    configs.push_back({"+ constriction weights", o});
    o.refine_starts = 3;
    configs.push_back({"+ GN from 3 starts", o});
    o.max_restarts = 3;
    configs.push_back({"+ up to 3 restarts (= default)", o});
    configs.push_back({"paper + robot motion check (rule 5)",
                       planner::preset_options(planner::Preset::kPaper), true});
    configs.push_back({"default + robot motion check (rule 5)",
                       planner::preset_options(planner::Preset::kDefault), true});
    configs.push_back({"default at 40x40", [] {
                         auto d = planner::preset_options(planner::Preset::kDefault);
                         d.swarm = 40;
                         d.iterations = 40;
                         return d;
                       }()});
  }
  std::printf("planner_bench: %d seeded balls (bench/suite.hpp), single thread, "
              "all figures from this run\n\n", balls);

  // 1. Targets reachable by construction.
  const auto reachable = bench::make_reachable_suite(balls);
  std::vector<bench::SuiteCase> suite_b;
  for (const auto& r : reachable) {
    if (r.constructed) suite_b.push_back(r.c);
  }
  std::printf("## Reachable targets (the landing of a random feasible strike): %zu of %d balls"
              " (the other %zu have no feasible strike landing on the opponent's half in 400"
              " random draws)\n\n",
              suite_b.size(), balls, static_cast<std::size_t>(balls) - suite_b.size());
  print_header();
  if (!only.empty()) {
    for (const auto& c : configs) {
      if (c.name == only) print_row(run(c, suite_b));
    }
    return 0;
  }
  for (const auto& c : configs) print_row(run(c, suite_b));

  // 2. Uniform targets over the opponent's half, as the issue specifies. Many are not
  // reachable at all: the racket is always normal to y, so the ball's sideways velocity changes
  // only by friction (at most μ·Δv_n, and the rolling cap).
  const auto suite_a = bench::make_suite(balls);
  std::printf("\n## Uniform targets over the opponent's half: %d balls\n\n", balls);
  print_header();
  std::vector<bool> default_feasible;
  for (const auto& c : configs) {
    if (quick && c.name != "default" && c.name.rfind("paper", 0) != 0) continue;
    print_row(run(c, suite_a, c.name == "default" ? &default_feasible : nullptr));
  }
  // Which uniform targets can be reached at all (within 1 cm), by a far longer search.
  // The default preset's rules (ranked, legal landing required), searched ~20x longer.
  Config longer{"long search (default preset at 100x200, GN 8)",
                planner::preset_options(planner::Preset::kDefault)};
  longer.options.swarm = 100;
  longer.options.iterations = 200;
  longer.options.refine_iterations = 8;
  const planner::StrikeModel model;
  int reach = 0, default_hits = 0, long_feasible = 0, default_infeasible = 0, found_more = 0;
  for (std::size_t i = 0; i < suite_a.size(); ++i) {
    planner::PlanRequest req;
    req.ball = suite_a[i].ball;
    req.target = suite_a[i].target;
    req.options = longer.options;
    req.options.seed = 7 + i;
    const auto lp = planner::plan_strike(model, req);
    req.options = planner::preset_options(planner::Preset::kDefault);
    req.options.seed = 1000 + i;
    const auto dp = planner::plan_strike(model, req);
    long_feasible += lp.feasible;
    if (!dp.feasible) {
      ++default_infeasible;
      found_more += lp.feasible;
    }
    if (lp.feasible && lp.outcome.error <= 0.01) {
      ++reach;
      default_hits += dp.feasible && dp.outcome.error <= 0.01;
    }
  }
  std::printf("\n%s: %d of %d balls have a feasible strike; %d targets are reachable within"
              " 1 cm. The default preset lands %d of those %d within 1 cm (%.2f%%). Of the %d"
              " balls the default preset finds infeasible, the long search finds a feasible"
              " strike for %d.\n",
              longer.name.c_str(), long_feasible, balls, reach, default_hits, reach,
              reach ? 100.0 * default_hits / reach : 0.0, default_infeasible, found_more);
  return 0;
}
