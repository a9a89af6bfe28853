// `pingpong evaluate` (issue 17): every strategy against every opponent with every robot, N
// matches a cell, played on a pool of worker threads, each match whole on one worker with
// match::play_match, configured as `pingpong match` configures it (service::make_match_config).
//
// Seeds: match k (0-based) of every cell is played with seed S + k, S the base seed. Every cell
// therefore meets the same N seeds (the cells are paired), and any match replays alone with
// `pingpong match --seed S+k` and the cell's strategy, opponent and robot. The outcomes are kept
// by their index (cell, k), so what is played and reported does not depend on the number of
// threads or on which worker played which match.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/match/match.hpp"
#include "server/api/robot_api.hpp"
#include "server/store/store.hpp"

namespace pingpong::cli {

// The largest --matches and --threads evaluate accepts.
inline constexpr int kMaxEvaluateMatches = 100000;
inline constexpr int kMaxEvaluateThreads = 256;

struct EvaluateSpec {
  std::vector<std::string> strategies;  // registry names, their default parameters
  std::vector<match::OpponentProfile> opponents;
  std::vector<api::RobotChoice> robots;
  int matches = 20;        // per cell
  std::uint64_t seed = 1;  // match k of a cell: seed + k
  int best_of = 1;
  std::string preset = "default";
  match::SensingConfig sensing;
  int threads = 1;
};

// One cell of the matrix, by its indices into the spec's lists.
struct EvaluateCell {
  int strategy = 0, opponent = 0, robot = 0;
};

// What one match gave.
struct MatchOutcome {
  std::uint64_t seed = 0;
  match::MatchSummary summary;
  std::vector<double> placement_errors;  // |landing − target| of each robot strike that landed [m]
  std::int64_t match_id = 0;             // its row in --db, 0 without one
};

struct EvaluateRun {
  std::vector<EvaluateCell> cells;    // strategies outermost, then opponents, then robots
  std::vector<MatchOutcome> matches;  // cell c's match k at c * spec.matches + k
};

// The cells in their order (strategies × opponents × robots, the last varying fastest).
std::vector<EvaluateCell> evaluate_cells(const EvaluateSpec& spec);

// The seed of match k of every cell: spec.seed + k.
std::uint64_t evaluate_seed(const EvaluateSpec& spec, int k);

// Checks the spec (FieldError "strategies", "opponents", "robots", "matches", "seed", "threads",
// "best_of", "preset", or the sensing's field) without playing anything.
void check_spec(const EvaluateSpec& spec);

// Called after each match ends (done of total), from the worker that played it, one call at a
// time.
using EvaluateProgress = std::function<void(int done, int total)>;

// Plays every match. With `db`, each is recorded as `pingpong match --db` records it (a row
// created when it starts, its rallies as they end); the caller flushes. The first exception a
// worker throws stops the others after their current match and is rethrown here, after the
// matches it interrupted are marked aborted.
EvaluateRun run_evaluate(const EvaluateSpec& spec, store::Store* db = nullptr,
                         const EvaluateProgress& progress = {});

}  // namespace pingpong::cli
