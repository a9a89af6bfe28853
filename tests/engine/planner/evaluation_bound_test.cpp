// planner::evaluation_bound: never below what plan_strike really spends (StrikePlan::evaluations)
// over the accuracy suite's balls (uniform targets, so restarts and infeasible balls occur), for
// both presets, objective terms (the null-space steps), robustness, compensation, a warm start
// and the wrist; exact for the paper's preset (a swarm and nothing else).
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "bench/suite.hpp"
#include "engine/planner/evaluation_bound.hpp"

namespace pingpong::planner {
namespace {

struct Config {
  std::string name;
  PlannerOptions options;
  bool wrist = false;
  bool objectives = false;
  bool warm_start = false;
};

std::vector<Config> configs() {
  std::vector<Config> out;
  out.push_back({"paper", preset_options(Preset::kPaper)});
  out.push_back({"default", preset_options(Preset::kDefault)});
  Config terms{"default+objectives", preset_options(Preset::kDefault)};
  terms.objectives = true;
  out.push_back(terms);
  Config comp{"default+compensate", preset_options(Preset::kDefault)};
  comp.options.compensate = true;
  out.push_back(comp);
  Config refine{"paper+refine", preset_options(Preset::kPaper)};
  refine.options.refine_iterations = 12;
  refine.options.refine_starts = 8;
  refine.objectives = true;
  out.push_back(refine);
  Config wrist{"wrist default+compensate", preset_options(Preset::kDefault)};
  wrist.options.compensate = true;
  wrist.wrist = true;
  wrist.objectives = true;
  out.push_back(wrist);
  Config robust{"wrist default+robustness", preset_options(Preset::kDefault)};
  robust.options.robustness = 1.0;  // a min-sensitivity term: terms without objectives
  robust.wrist = true;
  out.push_back(robust);
  Config warm{"default+warm start", preset_options(Preset::kDefault)};
  warm.warm_start = true;
  out.push_back(warm);
  return out;
}

TEST(EvaluationBound, NeverBelowWhatThePlannerSpends) {
  const auto suite = bench::make_suite(30);
  const StrikeModel paper;
  const StrikeModel wrist = with_robot(StrikeModel{}, robot::wrist_robot());
  for (const Config& c : configs()) {
    const StrikeModel& model = c.wrist ? wrist : paper;
    const int dims = c.wrist ? kWristDims : kPaperDims;
    const long bound = evaluation_bound(c.options, dims, c.warm_start);
    long most = 0;
    for (const auto& s : suite) {
      PlanRequest request;
      request.ball = s.ball;
      request.target = s.target;
      request.options = c.options;
      if (c.objectives) {
        request.objectives = {{Quantity::kLandingSpeed, Goal::kMax, 0.5},
                              {Quantity::kNetClearance, Goal::kMax, 0.2}};
      }
      if (c.warm_start) request.warm_start = make_strike(0.3, Vec3(0.2, 1.5, 1.0));
      const StrikePlan plan = plan_strike(model, request);
      EXPECT_LE(plan.evaluations, bound) << c.name;
      most = std::max(most, plan.evaluations);
    }
    // The bound is not vacuous: within 20× of the worst ball seen.
    EXPECT_LE(bound, 20 * most) << c.name << ": bound " << bound << ", most " << most;
  }
}

TEST(EvaluationBound, ThePapersPresetIsTheSwarmExactly) {
  const PlannerOptions paper = preset_options(Preset::kPaper);
  EXPECT_EQ(evaluation_bound(paper, kPaperDims), 10 * 21);
  PlannerOptions big = paper;
  big.swarm = 1000;
  big.iterations = 199;
  EXPECT_EQ(evaluation_bound(big, kPaperDims), 200000);
  // The default preset: 4 attempts of a 20 × 21 swarm and 3 refinements of 4 iterations.
  const PlannerOptions def = preset_options(Preset::kDefault);
  EXPECT_EQ(evaluation_bound(def, kPaperDims), 4 * (420 + 3 * (2 + 4 * 18)) + 3);
  EXPECT_EQ(evaluation_bound(def, kWristDims), 4 * (420 + 3 * (2 + 4 * 22)) + 3);
}

TEST(EvaluationBound, SaturatesInsteadOfOverflowing) {
  PlannerOptions o = preset_options(Preset::kDefault);
  o.swarm = std::numeric_limits<int>::max();
  o.iterations = std::numeric_limits<int>::max();
  o.max_restarts = std::numeric_limits<int>::max();
  EXPECT_EQ(evaluation_bound(o, kWristDims), std::numeric_limits<long>::max());
}

}  // namespace
}  // namespace pingpong::planner
