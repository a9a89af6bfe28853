// Simulated rallies per second on one core (issue 6): whole matches (engine/match/match.hpp) of
// the `random` strategy against each opponent profile, for the paper and default planner presets,
// both compensated (the match default), with the match's default world variation, sensor and
// actuator noise and no observer. Matches of seeds 1, 2, … are played until at least --rallies
// rallies; the wall time covers play_match only. Each row is played with the world's adaptive
// integrator and with the fixed 1 ms RK4 reference (issue 17), side by side in one run.
// Usage: match_bench [--rallies N] [--sensing state|camera] [--integrator both|adaptive|rk4]
//                    [--robot paper|wrist] [--preset both|paper|default] [--tolerance E]
// (--tolerance: the adaptive world's error per step, WorldFlightParams::tolerance.)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/match/match.hpp"
#include "strategies/registry.hpp"

using namespace pingpong;

int main(int argc, char** argv) {
  int min_rallies = 300;
  const char* sensing = "state";
  const char* integrators = "both";
  const char* robot_name = "paper";
  const char* presets = "both";
  double tolerance = physics::WorldFlightParams{}.tolerance;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--rallies") && i + 1 < argc) min_rallies = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--sensing") && i + 1 < argc) sensing = argv[++i];
    if (!std::strcmp(argv[i], "--integrator") && i + 1 < argc) integrators = argv[++i];
    if (!std::strcmp(argv[i], "--robot") && i + 1 < argc) robot_name = argv[++i];
    if (!std::strcmp(argv[i], "--preset") && i + 1 < argc) presets = argv[++i];
    if (!std::strcmp(argv[i], "--tolerance") && i + 1 < argc) tolerance = std::atof(argv[++i]);
  }
  auto one_of = [](const char* flag, const char* value, std::initializer_list<const char*> ok) {
    for (const char* o : ok) {
      if (!std::strcmp(value, o)) return;
    }
    std::fprintf(stderr, "match_bench: %s: unknown value \"%s\"\n", flag, value);
    std::exit(2);
  };
  one_of("--sensing", sensing, {"state", "camera"});
  one_of("--integrator", integrators, {"both", "adaptive", "rk4"});
  one_of("--robot", robot_name, {"paper", "wrist"});
  one_of("--preset", presets, {"both", "paper", "default"});
  if (!(tolerance > 0.0)) {
    std::fprintf(stderr, "match_bench: --tolerance must be > 0\n");
    return 2;
  }
  using Integrator = physics::WorldFlightParams::Integrator;
  std::vector<Integrator> which;
  if (std::strcmp(integrators, "rk4") != 0) which.push_back(Integrator::kAdaptive);
  if (std::strcmp(integrators, "adaptive") != 0) which.push_back(Integrator::kRk4);
  const bool camera = !std::strcmp(sensing, "camera");
  const bool wrist = !std::strcmp(robot_name, "wrist");
  std::vector<planner::Preset> which_presets;
  if (std::strcmp(presets, "default") != 0) which_presets.push_back(planner::Preset::kPaper);
  if (std::strcmp(presets, "paper") != 0) which_presets.push_back(planner::Preset::kDefault);
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  std::printf(
      "match_bench: best-of-5 matches, strategy random, at least %d rallies per row, one "
      "core, no observer, %s sensing, the %s robot\n\n",
      min_rallies, camera ? "camera" : "state", wrist ? "wrist" : "paper's");
  std::printf(
      "| preset | opponent | world integrator | matches | rallies | robot strikes per "
      "rally | robot returns on table | mean miss [cm] | robot points | rallies/s | µs/rally |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  const match::OpponentProfile profiles[] = {match::beginner(), match::intermediate(),
                                             match::advanced()};
  for (const auto preset : which_presets) {
    for (const auto& profile : profiles) {
      for (const Integrator integrator : which) {
        match::MatchConfig config;
        config.opponent = profile;
        config.planner = match::match_planner_options(preset);
        config.nominal.flight.integrator = integrator;
        config.nominal.flight.tolerance = tolerance;
        config.sensing.mode = camera ? match::Sensing::kCamera : match::Sensing::kState;
        if (wrist) config.robot = robot::wrist_robot();
        int matches = 0, rallies = 0, strikes = 0, on_table = 0, robot_points = 0;
        double seconds = 0.0, miss_sum = 0.0;
        while (rallies < min_rallies) {
          config.seed = static_cast<std::uint64_t>(matches + 1);
          const auto t0 = std::chrono::steady_clock::now();
          const match::MatchSummary s = match::play_match(config, *strategy);
          const auto t1 = std::chrono::steady_clock::now();
          seconds += std::chrono::duration<double>(t1 - t0).count();
          ++matches;
          rallies += s.rallies;
          strikes += s.robot_strikes;
          on_table += s.robot_returns_on_table;
          miss_sum += s.mean_landing_error * s.robot_strikes;  // matches weighted by strikes
          robot_points += s.robot_points;
        }
        std::printf("| %s | %s | %s | %d | %d | %.2f | %.1f%% | %.1f | %.1f%% | %.0f | %.0f |\n",
                    preset == planner::Preset::kPaper ? "paper" : "default", profile.name.c_str(),
                    integrator == Integrator::kRk4 ? "RK4 1 ms" : "adaptive", matches, rallies,
                    static_cast<double>(strikes) / rallies, 100.0 * on_table / std::max(strikes, 1),
                    100.0 * miss_sum / std::max(strikes, 1), 100.0 * robot_points / rallies,
                    rallies / seconds, 1e6 * seconds / rallies);
      }
    }
  }
  return 0;
}
