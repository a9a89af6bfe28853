// The peer comparison: our PSO (plan_strike) against pagmo2's PSO and DE, minimising the very same
// StrikeProblem cost (MODEL §6) on the same seeded suite (bench/suite.hpp).
// Usage: peer_bench [--balls N]
//
// What is compared, and how:
// - Our planner runs exactly as plan_strike runs it, with the paper preset (10x20, +inf for an
//   infeasible strike, as published) and the default preset (24x30, ranked infeasible costs,
//   Gauss-Newton refinement); two extra rows run it at the pagmo rows' settings (ranked costs, no
//   refinement) so that the same cost is compared at the same budget.
// - pagmo's algorithms minimise StrikeProblem::cost through a user-defined problem (fitness,
//   get_bounds) whose box is StrikeProblem::lower()/upper(), with InfeasiblePolicy::kRanked: a flat
//   +inf plateau breaks DE (its difference vectors and its f-tolerance stop see inf − inf = NaN)
//   and gives PSO nothing to follow, so every pagmo row uses the ranked costs.
// - pagmo::pso, variant 1 (inertia weight; r1, r2 drawn per dimension: the paper's eq. 1),
//   neighb_type 1 (gbest), omega 0.6, eta1 = eta2 = 1.5, max_vel 1.0 (the widest pagmo allows,
//   i.e. a velocity clamp at the box width; the paper has none). pagmo's PSO updates Gbest as soon
//   as a particle improves (ours: once per iteration), draws initial velocities in ±max_vel·width
//   (ours: ±0.1·width) and uses the same absorbing walls (clamp, velocity 0).
// - pagmo::de with its defaults (F 0.8, CR 0.9, variant 2 rand/1/exp, ftol = xtol = 1e-6, which
//   may stop it early: the evaluations column counts what it used).
// - Budgets: population 10 and 20 generations (10 + 10·20 = 210 evaluations, the paper's 10x20),
//   and population 24, 30 generations (744, the default preset's swarm).
// - Seeds: ball i uses seed 1000 + i for our planner, for the pagmo population and for the pagmo
//   algorithm. Single thread: a plain pagmo::population (no bfe) evolved by algorithm::evolve (no
//   island or archipelago), so pagmo starts no thread.
// - Times: steady_clock around one whole solve per ball, median over the suite. For pagmo that is
//   StrikeProblem construction, pagmo::problem and pagmo::population construction (the initial
//   population is evaluated there), evolve and the champion's evaluation; for ours, plan_strike.
// - Evaluations: counted by the UDP's fitness (checked against pagmo's own fevals) and
//   StrikePlan::evaluations for ours (the final evaluation of the returned strike is not counted
//   on either side).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "bench/suite.hpp"

using namespace pingpong;
using planner::InfeasiblePolicy;
using planner::PlannerOptions;
using planner::StrikeVector;

namespace {

// StrikeProblem as a pagmo user-defined problem. pagmo copies the UDP into its problem and the
// problem into each population it evolves, so both members are pointers to objects that outlive
// the solve: the counter is shared by every copy.
// pagmo's decision vector (4 or 6 components) as a strike vector.
StrikeVector to_strike(const pagmo::vector_double& x) {
  StrikeVector p = StrikeVector::Zero();
  for (std::size_t k = 0; k < x.size() && k < 6; ++k) p[static_cast<Eigen::Index>(k)] = x[k];
  return p;
}

struct StrikeUdp {
  const planner::StrikeProblem* problem = nullptr;
  long* evaluations = nullptr;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    ++*evaluations;
    return {problem->cost(to_strike(x))};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const StrikeVector lo = problem->lower(), hi = problem->upper();
    const auto n = static_cast<Eigen::Index>(problem->dims());
    return {pagmo::vector_double(lo.data(), lo.data() + n),
            pagmo::vector_double(hi.data(), hi.data() + n)};
  }
  std::string get_name() const { return "pingpong StrikeProblem"; }
};

enum class Kind { kOurs, kPagmoPso, kPagmoDe };

struct Config {
  std::string name;
  Kind kind = Kind::kOurs;
  PlannerOptions ours;          // kOurs
  unsigned population = 10;     // pagmo
  unsigned generations = 20;    // pagmo
  double max_vel = 1.0;         // pagmo::pso
  // pagmo: StrikeProblem's require_legal_landing for a valid target, copied from the preset the
  // row is compared with, so that both sides minimise the very same cost.
  bool legal_landing = false;
};

// One solve of one ball.
struct Result {
  bool feasible = false;
  double error = std::numeric_limits<double>::infinity();  // [m], feasible only
  long evaluations = 0;
  double us = 0.0;
};

struct Summary {
  std::vector<Result> per_ball;
  long fevals_mismatch = 0;  // balls where our counter and pagmo's fevals disagree
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

Result solve_ours(const planner::StrikeModel& model, const bench::SuiteCase& c,
                  const PlannerOptions& options, std::uint64_t seed) {
  planner::PlanRequest req;
  req.ball = c.ball;
  req.target = c.target;
  req.options = options;
  req.options.seed = seed;
  const auto t0 = std::chrono::steady_clock::now();
  const planner::StrikePlan plan = planner::plan_strike(model, req);
  const auto t1 = std::chrono::steady_clock::now();
  Result r;
  r.us = std::chrono::duration<double, std::micro>(t1 - t0).count();
  r.evaluations = plan.evaluations;
  r.feasible = plan.feasible;
  if (plan.feasible) r.error = plan.outcome.error;
  return r;
}

Result solve_pagmo(const planner::StrikeModel& model, const bench::SuiteCase& c, const Config& cfg,
                   unsigned seed, long* mismatch) {
  Result r;
  long count = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const bool valid = planner::target_is_valid(model.table, c.target);
  const planner::StrikeProblem problem(model, c.ball, c.target, {}, !valid || cfg.legal_landing,
                                       InfeasiblePolicy::kRanked);
  planner::StrikeOutcome outcome;
  outcome.infeasibility = planner::Infeasibility::kOutOfReach;
  unsigned long long fevals = 0;
  if (problem.has_window()) {  // as plan_strike: no window, nothing to search
    pagmo::population pop{StrikeUdp{&problem, &count}, cfg.population, seed};
    if (cfg.kind == Kind::kPagmoPso) {
      const pagmo::pso algo(cfg.generations, 0.6, 1.5, 1.5, cfg.max_vel, /*variant=*/1u,
                            /*neighb_type=*/1u, /*neighb_param=*/4u, /*memory=*/false, seed);
      pop = algo.evolve(pop);
    } else {
      const pagmo::de algo(cfg.generations, 0.8, 0.9, 2u, 1e-6, 1e-6, seed);
      pop = algo.evolve(pop);
    }
    fevals = pop.get_problem().get_fevals();
    const pagmo::vector_double x = pop.champion_x();
    outcome = problem.evaluate(to_strike(x));
  }
  const auto t1 = std::chrono::steady_clock::now();
  r.us = std::chrono::duration<double, std::micro>(t1 - t0).count();
  r.evaluations = count;
  if (static_cast<unsigned long long>(count) != fevals) ++*mismatch;
  r.feasible = outcome.feasible();
  if (r.feasible) r.error = outcome.error;
  return r;
}

// `index[k]`: ball k's index in the suite bench::make_suite draws (its seed is 1000 + that).
Summary run(const Config& cfg, const std::vector<bench::SuiteCase>& suite,
            const std::vector<std::size_t>& index) {
  const planner::StrikeModel model;
  Summary s;
  s.per_ball.reserve(suite.size());
  for (std::size_t i = 0; i < suite.size(); ++i) {
    const std::uint64_t seed = 1000 + index[i];
    if (cfg.kind == Kind::kOurs) {
      s.per_ball.push_back(solve_ours(model, suite[i], cfg.ours, seed));
    } else {
      s.per_ball.push_back(
          solve_pagmo(model, suite[i], cfg, static_cast<unsigned>(seed), &s.fevals_mismatch));
    }
  }
  return s;
}

void print_row(const Config& cfg, const Summary& s) {
  std::vector<double> us, evals, errors;
  int feasible = 0, in1 = 0, in5 = 0;
  for (const Result& r : s.per_ball) {
    us.push_back(r.us);
    evals.push_back(static_cast<double>(r.evaluations));
    if (!r.feasible) continue;
    ++feasible;
    errors.push_back(r.error);
    in1 += r.error <= 0.01;
    in5 += r.error <= 0.05;
  }
  const int total = static_cast<int>(s.per_ball.size());
  const auto pct = [](int n, int of) { return of ? 100.0 * n / of : 0.0; };
  std::string shape;
  if (cfg.kind == Kind::kOurs) {
    shape = std::to_string(cfg.ours.swarm) + "x" + std::to_string(cfg.ours.iterations);
  } else {
    shape = std::to_string(cfg.population) + "x" + std::to_string(cfg.generations);
  }
  std::printf("| %s | %s | %.0f (%.0f-%.0f) | %.1f | %.2f%% (%.2f%%) | %.2f%% (%.2f%%) | %.4f | "
              "%.1f%% (%d) |\n",
              cfg.name.c_str(), shape.c_str(), quantile(evals, 0.5), quantile(evals, 0.0),
              quantile(evals, 1.0), quantile(us, 0.5), pct(in1, total), pct(in1, feasible),
              pct(in5, total), pct(in5, feasible), 100.0 * quantile(errors, 0.5),
              pct(total - feasible, total), total - feasible);
}

// Where `peer` beat `ours`, ball by ball.
void print_head_to_head(const std::string& peer_name, const Summary& peer,
                        const std::string& ours_name, const Summary& ours,
                        const std::vector<std::size_t>& index) {
  int only_peer = 0, only_ours = 0, peer_closer = 0, ours_closer = 0;
  double worst_gap = 0.0;  // ours − peer error [m], both feasible
  std::size_t worst = 0;
  for (std::size_t i = 0; i < peer.per_ball.size(); ++i) {
    const Result& a = peer.per_ball[i];
    const Result& b = ours.per_ball[i];
    if (a.feasible && !b.feasible) ++only_peer;
    if (b.feasible && !a.feasible) ++only_ours;
    if (!a.feasible || !b.feasible) continue;
    if (a.error + 1e-3 < b.error) ++peer_closer;
    if (b.error + 1e-3 < a.error) ++ours_closer;
    if (b.error - a.error > worst_gap) {
      worst_gap = b.error - a.error;
      worst = i;
    }
  }
  std::printf("| %s | %s | %d | %d | %d | %d |", peer_name.c_str(), ours_name.c_str(), only_peer,
              only_ours, peer_closer, ours_closer);
  if (worst_gap > 0.0) {
    std::printf(" ball %zu: %.2f cm vs %.2f cm |\n", index[worst], 100.0 * ours.per_ball[worst].error,
                100.0 * peer.per_ball[worst].error);
  } else {
    std::printf(" - |\n");
  }
}

std::string format_label(const char* fmt, double a, double b) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, fmt, a, b);
  return buffer;
}

PlannerOptions ranked(int swarm, int iterations, bool legal_landing) {
  PlannerOptions o;
  o.require_legal_landing = legal_landing;
  o.swarm = swarm;
  o.iterations = iterations;
  o.infeasible = InfeasiblePolicy::kRanked;
  o.refine_iterations = 0;
  return o;
}

Config pagmo_config(const std::string& name, Kind kind, unsigned population, unsigned generations,
                    bool legal_landing, double max_vel = 1.0) {
  Config c;
  c.legal_landing = legal_landing;
  c.name = name;
  c.kind = kind;
  c.population = population;
  c.generations = generations;
  c.max_vel = max_vel;
  return c;
}

// One suite: the main table, its notes and the ball-by-ball comparison.
void run_suite(const std::vector<Config>& configs, const std::vector<bench::SuiteCase>& suite,
               const std::vector<std::size_t>& index) {
  const int balls = static_cast<int>(suite.size());
  int no_window = 0;
  {
    const planner::StrikeModel model;
    for (const auto& c : suite) {
      const planner::StrikeProblem p(model, c.ball, c.target, {}, false, InfeasiblePolicy::kRanked);
      no_window += !p.has_window();
    }
  }
  std::printf("| optimiser | pop x gen | evals median (min-max) | median us | within 1 cm: all "
              "(feasible) | within 5 cm: all (feasible) | median error cm | best infeasible |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::vector<Summary> results;
  long mismatches = 0;
  for (const auto& c : configs) {
    results.push_back(run(c, suite, index));
    mismatches += results.back().fevals_mismatch;
    print_row(c, results.back());
    std::fflush(stdout);
  }
  std::printf("\n- Shares \"all\" are of the %d balls; \"(feasible)\" of the balls that row found a "
              "feasible strike for (as planner_bench reports them). Median error over feasible "
              "plans.\n",
              balls);
  std::printf("- %d of the %d balls never pass through the workspace (no T window): every "
              "optimiser reports them infeasible without evaluating anything.\n",
              no_window, balls);
  std::printf("- Evaluations counted in the UDP's fitness; pagmo's own fevals disagreed on %ld "
              "solves.\n",
              mismatches);

  std::printf("\nBall by ball (a difference of more than 1 mm counts; \"only X feasible\": X "
              "found a feasible strike, the other did not):\n\n");
  std::printf("| peer | ours | only peer feasible | only ours feasible | peer closer | ours "
              "closer | largest gap in the peer's favour: suite ball, ours vs peer |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  const auto label = [&](std::size_t k) {
    const Config& c = configs[k];
    if (c.kind == Kind::kOurs) return c.name;
    return c.name + " " + std::to_string(c.population) + "x" + std::to_string(c.generations);
  };
  // Each pagmo row against ours at its budget (by row name and shape).
  const auto find = [&](const std::string& name, int shape) {
    for (std::size_t k = 0; k < configs.size(); ++k) {
      const Config& c = configs[k];
      const int n = c.kind == Kind::kOurs ? c.ours.swarm * 1000 + c.ours.iterations
                                          : static_cast<int>(c.population * 1000 + c.generations);
      if (c.name == name && (shape == 0 || n == shape)) return k;
    }
    std::fprintf(stderr, "peer_bench: no row %s\n", name.c_str());
    std::exit(1);
  };
  const std::pair<std::size_t, std::size_t> pairs[] = {
      {find("pagmo::pso v1 gbest", 10020), find("ours: paper preset (+inf)", 0)},
      {find("pagmo::pso v1 gbest", 10020), find("ours: 10x20 ranked", 0)},
      {find("pagmo::de (defaults)", 10020), find("ours: 10x20 ranked", 0)},
      {find("pagmo::pso v1 gbest", 24030), find("ours: 24x30 ranked, legal landings", 0)},
      {find("pagmo::pso v1 gbest", 24030), find("ours: default preset", 0)},
      {find("pagmo::de (defaults)", 24030), find("ours: 24x30 ranked, legal landings", 0)},
      {find("pagmo::de (defaults)", 24030), find("ours: default preset", 0)}};
  for (const auto& [peer, ours] : pairs) {
    print_head_to_head(label(peer), results[peer], label(ours), results[ours], index);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int balls = 1000;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--balls") && i + 1 < argc) {
      balls = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: peer_bench [--balls N]\n");
      return 2;
    }
  }
  if (balls < 1) {
    std::fprintf(stderr, "peer_bench: --balls must be >= 1\n");
    return 2;
  }
  const PlannerOptions paper = planner::preset_options(planner::Preset::kPaper);
  const PlannerOptions def = planner::preset_options(planner::Preset::kDefault);
  const bool paper_legal = paper.require_legal_landing, default_legal = def.require_legal_landing;

  std::vector<Config> configs;
  configs.push_back({"ours: paper preset (+inf)", Kind::kOurs, paper});
  configs.push_back({"ours: 10x20 ranked", Kind::kOurs, ranked(10, 20, paper_legal)});
  configs.push_back({"ours: default preset", Kind::kOurs, def});
  // Our swarm with pagmo's coefficients and cost at 24x30: the PSO implementations side by side.
  PlannerOptions ranked24 = ranked(24, 30, default_legal);
  configs.push_back({"ours: 24x30 ranked, legal landings", Kind::kOurs, ranked24});
  // The default preset's rules (coefficients, ranked costs, legal landings) at pagmo's 24x30
  // budget, without its refinement and restarts: the swarm alone, at the same budget.
  PlannerOptions def_swarm = def;
  def_swarm.swarm = 24;
  def_swarm.iterations = 30;
  def_swarm.refine_iterations = 0;
  def_swarm.max_restarts = 0;
  configs.push_back({format_label("ours: default's swarm rules (w %.2f, C %.2f), no GN/restarts",
                                  def.inertia, def.cognitive),
                     Kind::kOurs, def_swarm});
  configs.push_back(pagmo_config("pagmo::pso v1 gbest", Kind::kPagmoPso, 10, 20, paper_legal));
  configs.push_back(
      pagmo_config("pagmo::pso v1 gbest, max_vel 0.5", Kind::kPagmoPso, 10, 20, paper_legal, 0.5));
  configs.push_back(pagmo_config("pagmo::de (defaults)", Kind::kPagmoDe, 10, 20, paper_legal));
  configs.push_back(pagmo_config("pagmo::pso v1 gbest", Kind::kPagmoPso, 24, 30, default_legal));
  configs.push_back(pagmo_config("pagmo::de (defaults)", Kind::kPagmoDe, 24, 30, default_legal));

  std::printf("peer_bench: %d seeded balls (bench/suite.hpp), single thread, the same "
              "StrikeProblem cost for every optimiser; all figures from this run\n\n",
              balls);
  std::printf("- pagmo rows minimise StrikeProblem::cost with InfeasiblePolicy::kRanked (a flat "
              "+inf breaks DE). pagmo::pso(gen, omega 0.6, eta1 1.5, eta2 1.5, max_vel 1.0 unless "
              "stated, variant 1 = inertia weight with r1, r2 per dimension, neighb_type 1 = "
              "gbest); pagmo::de(gen, F 0.8, CR 0.9, variant 2 = rand/1/exp, ftol 1e-6, xtol "
              "1e-6). Population + gen x population evaluations: 10x20 = 210, 24x30 = 744.\n");
  std::printf("- Seeds: 1000 + ball index, for our planner and for pagmo's population and "
              "algorithm. Times: steady_clock around the whole solve of one ball (pagmo: problem "
              "and population construction included), median.\n");
  std::printf("- The default preset now is %dx%d (w %.4g, C1 %.4g, C2 %.4g), Gauss-Newton %d "
              "iterations from %d starts, up to %d restarts while the landing misses by more "
              "than %.1f mm: its evaluations vary per ball (column 3). The pagmo rows keep the "
              "24x30 = 744 budget.\n",
              def.swarm, def.iterations, def.inertia, def.cognitive, def.social,
              def.refine_iterations, def.refine_starts, def.max_restarts,
              1000.0 * def.restart_tolerance);
  std::printf("- Our extra rows: \"10x20 ranked\" and \"24x30 ranked, legal landings\" are our "
              "swarm with pagmo's coefficients (w 0.6, C1 = C2 = 1.5) on pagmo's cost, no "
              "refinement: the two PSO implementations side by side. \"default's swarm rules\" "
              "is the default preset without its refinement and restarts, at 24x30.\n");
  std::printf("- Landing off the opponent's half counts as infeasible (require_legal_landing) "
              "for the 10x20 rows: %s; for the 24x30 rows: %s (copied from the paper and the "
              "default preset).\n",
              paper_legal ? "yes" : "no", default_legal ? "yes" : "no");

  std::printf("\n## Uniform targets over the opponent's half (bench::make_suite)\n\n");
  std::vector<std::size_t> all(static_cast<std::size_t>(balls));
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  run_suite(configs, bench::make_suite(balls), all);

  std::vector<bench::SuiteCase> reachable;
  std::vector<std::size_t> reachable_index;
  const auto constructed = bench::make_reachable_suite(balls);
  for (std::size_t i = 0; i < constructed.size(); ++i) {
    if (!constructed[i].constructed) continue;
    reachable.push_back(constructed[i].c);
    reachable_index.push_back(i);
  }
  std::printf("\n## Reachable targets (bench::make_reachable_suite: the landing of a random "
              "feasible strike): %zu of the %d balls\n\n",
              reachable.size(), balls);
  if (!reachable.empty()) run_suite(configs, reachable, reachable_index);
  return 0;
}
