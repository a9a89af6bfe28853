// The wrist robot against the paper's (issue 15), side by side in one run:
//  1. reach: the share of uniform targets over the opponent's half that a plan lands within 1 cm
//     of, on the benchmark suite's balls (bench/suite.hpp), for the default preset and a long
//     search (swarm 60, 100 iterations, 6 restarts), every strike legal by MODEL §6/§8;
//  2. plan time per preset and robot (median, p90), one core;
//  3. matches: for each robot × opponent, best-of-1 matches of each built-in strategy (seeds
//     1..--seeds), the match defaults (compensation, noise, world variation): the share of the
//     robot's rally strikes (serves excluded) that land on the opponent's half, the median
//     distance of their landings from the strategy's target, and the robot's win rate.
// Usage: wrist_bench [--balls N] [--seeds N] [--matches-only]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/suite.hpp"
#include "engine/match/match.hpp"
#include "strategies/registry.hpp"

using namespace pingpong;

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

struct Returns : match::MatchObserver {
  bool serve = false;
  int strikes = 0, on_half = 0;
  std::vector<double> distance;
  void on_strike_planned(const planner::StrikePlan&, const match::ShotIntent&,
                         const match::StrikePlanInfo& info) override {
    serve = info.serve;
  }
  void on_strike_executed(const match::StrikeExecuted& s) override {
    if (serve) return;
    ++strikes;
    if (s.on_opponent_half) ++on_half;
    if (s.hit && s.landed) distance.push_back((s.landing - s.target).norm());
  }
};

}  // namespace

int main(int argc, char** argv) {
  int balls = 300, seeds = 6;
  bool matches_only = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--matches-only")) matches_only = true;
    if (!std::strcmp(argv[i], "--balls") && i + 1 < argc) balls = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = std::atoi(argv[++i]);
  }
  const robot::RobotModel robots[] = {robot::paper_robot(), robot::wrist_robot()};
  const char* robot_names[] = {"paper", "wrist"};
  const auto suite = bench::make_suite(balls);

  std::printf("wrist_bench: %d suite balls, uniform targets; one core\n\n", balls);
  if (!matches_only) std::printf("| robot | search | balls with a window | within 1 cm | share | median miss [mm] | "
              "plan median [µs] | plan p90 [µs] |\n|---|---|---|---|---|---|---|---|\n");
  struct Search {
    const char* name;
    planner::PlannerOptions options;
  };
  planner::PlannerOptions long_search = planner::preset_options(planner::Preset::kDefault);
  long_search.swarm = 60;
  long_search.iterations = 100;
  long_search.max_restarts = 6;
  const Search searches[] = {{"paper preset", planner::preset_options(planner::Preset::kPaper)},
                             {"default preset", planner::preset_options(planner::Preset::kDefault)},
                             {"long search", long_search}};
  for (int r = 0; r < 2 && !matches_only; ++r) {
    const planner::StrikeModel model = planner::with_robot(planner::StrikeModel{}, robots[r]);
    for (const auto& search : searches) {
      int windowed = 0, within = 0;
      std::vector<double> times, misses;
      for (const auto& c : suite) {
        planner::PlanRequest request;
        request.ball = c.ball;
        request.target = c.target;
        request.options = search.options;
        request.options.seed = 1;
        const auto t0 = std::chrono::steady_clock::now();
        const planner::StrikePlan plan = planner::plan_strike(model, request);
        times.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        if (!(plan.window_end > plan.window_begin)) continue;
        ++windowed;
        const bool legal =
            plan.feasible &&
            model.table.on_opponent_half(plan.outcome.landing.x(), plan.outcome.landing.y());
        misses.push_back(legal ? plan.outcome.error : 10.0);
        if (legal && plan.outcome.error <= 0.01) ++within;
      }
      std::printf("| %s | %s | %d | %d | %.1f %% | %.1f | %.0f | %.0f |\n", robot_names[r],
                  search.name, windowed, within, 100.0 * within / std::max(windowed, 1),
                  1e3 * percentile(misses, 0.5), 1e6 * percentile(times, 0.5),
                  1e6 * percentile(times, 0.9));
    }
  }

  std::printf("\nMatches: best-of-1, strategies random, corner and spin-heavy, seeds 1..%d each, "
              "match_planner_options (default preset, compensated, robustness 1), the match defaults' "
              "noise\n\n", seeds);
  std::printf("| robot | opponent | matches | rally strikes | on the opponent's half | median "
              "distance from target [cm] | robot wins |\n|---|---|---|---|---|---|---|\n");
  const match::OpponentProfile profiles[] = {match::beginner(), match::intermediate(),
                                             match::advanced()};
  for (int r = 0; r < 2; ++r) {
    Returns pooled;
    int pooled_matches = 0, pooled_wins = 0;
    for (const auto& profile : profiles) {
      Returns seen;
      int matches = 0, wins = 0;
      for (const char* name : {"random", "corner", "spin-heavy"}) {
        const auto strategy = strategies::Registry::global().create(name, nlohmann::json::object());
        for (int s = 1; s <= seeds; ++s) {
          match::MatchConfig config;
          config.robot = robots[r];
          config.opponent = profile;
          config.rules.best_of = 1;
          config.seed = static_cast<std::uint64_t>(s);
          const auto summary = match::play_match(config, *strategy, &seen);
          ++matches;
          if (summary.winner == match::Player::kRobot) ++wins;
        }
      }
      std::printf("| %s | %s | %d | %d | %.1f %% | %.1f | %.0f %% |\n", robot_names[r],
                  profile.name.c_str(), matches, seen.strikes,
                  100.0 * seen.on_half / std::max(seen.strikes, 1),
                  100.0 * percentile(seen.distance, 0.5), 100.0 * wins / std::max(matches, 1));
      pooled.strikes += seen.strikes;
      pooled.on_half += seen.on_half;
      pooled.distance.insert(pooled.distance.end(), seen.distance.begin(), seen.distance.end());
      pooled_matches += matches;
      pooled_wins += wins;
    }
    std::printf("| %s | all three | %d | %d | %.1f %% | %.1f | %.0f %% |\n", robot_names[r],
                pooled_matches, pooled.strikes, 100.0 * pooled.on_half / std::max(pooled.strikes, 1),
                100.0 * percentile(pooled.distance, 0.5),
                100.0 * pooled_wins / std::max(pooled_matches, 1));
  }
  return 0;
}
