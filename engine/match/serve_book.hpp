// The robot's serve book (issue 17): the serves it has worked out, one for each cell of a grid
// over the opponent's half, from which each serve of a match starts.
//
// Why. A serve is struck from the robot's own toss, which is the same ball every time but for its
// x (in line with the target) and the noise of the robot's reading of it. So two serves to
// nearby targets are nearly the same problem, and the full search (the swarm, its restarts and
// refinements: about 19 % of a state match's planning time) finds nearly the same strike for
// both. The book keeps, for each cell, the serve the full planner finds for the cell's centre on
// the nominal toss; a serve of the match starts from its cell's strike as a local plan
// (PlannerOptions::local_first: refined on the real toss and the real target, kept when it lands
// within local_tolerance of the target) and searches in full only when that fails. Only a planner
// with a refinement (the default preset) uses it: without one the local plan could not take the
// book's strike to the target, so the paper preset's serves search in full as before.
//
// Deterministic. A cell's serve is a function of the planning model, the planner options (their
// seed aside: each cell has its own fixed seed), the serve's objectives and the cell alone, not
// of when or by whom it was first asked for. So a book shared by many matches (`pingpong
// evaluate` shares one for each robot) plays every match exactly as a book of its own would, and
// `pingpong match --seed S` replays evaluate's match S.
//
// Thread-safe: the matches of `evaluate`'s workers share a book; a cell planned by two workers at
// once is planned twice and stored once (the two plans are the same).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "engine/physics/types.hpp"
#include "engine/planner/strike_planner.hpp"

namespace pingpong::match {

struct MatchConfig;

// The robot's toss before its serve: released kRobotTossHeight below its apex from behind its own
// end line, in line with the target (|x| ≤ kRobotTossMaxX), since the racket can turn the ball
// sideways only by friction.
inline constexpr double kRobotTossHeight = 0.20;  // [m]
inline constexpr double kRobotTossY = -1.45;      // [m]
inline constexpr double kRobotTossZ = 0.30;       // [m]
inline constexpr double kRobotTossMaxX = 0.6;     // [m]
physics::BallState robot_toss(const planner::Vec2& target, double gravity);

// A serve's plan request: `ball` (the robot's toss, or its reading of it) to `target`, the robot
// at rest at the ready pose, as every serve starts. The match's serves and the book's cells are
// planned from it, so the two cannot drift apart.
planner::PlanRequest serve_request(const planner::StrikeModel& model,
                                   const physics::BallState& ball, const planner::Vec2& target,
                                   const std::vector<planner::Objective>& objectives,
                                   const planner::PlannerOptions& options, std::uint64_t seed);

class ServeBook {
 public:
  static constexpr double kDefaultCell = 0.2;  // [m]: 8 × 7 cells, a target ≤ 14 cm from a centre

  // Throws std::invalid_argument naming `cell` unless it is finite and in [0.01, 1] m.
  ServeBook(planner::StrikeModel model, planner::PlannerOptions options,
            double cell = kDefaultCell);
  // A book for matches of `config`: the match's own planning model and planner options.
  static std::shared_ptr<ServeBook> for_match(const MatchConfig& config);

  // The book's serve for the cell that holds `target`, planned now if it is not in the book yet;
  // none when the target is off the opponent's half, the cell's serve is infeasible, or the
  // planner has no refinement (the paper preset: the local plan could only keep the book's strike
  // as it is, so such a planner serves by its full search, and the book stays empty).
  std::optional<planner::StrikeVector> serve_for(const planner::Vec2& target,
                                                 const std::vector<planner::Objective>& objectives);

  // Whether the book serves a match planned with this model and these options exactly as the
  // match's own book would: made for them (their seed, serve and local_first flags aside, which
  // the book sets itself; every other option counts, even one no serve reads, which is strict but
  // never wrong) with the match's own book's cells (kDefaultCell).
  bool fits(const planner::StrikeModel& model, const planner::PlannerOptions& options) const;

  // The cell that holds `target` and its centre (for tests and docs).
  std::pair<int, int> cell_of(const planner::Vec2& target) const;
  planner::Vec2 centre_of(std::pair<int, int> cell) const;
  std::size_t size() const;  // the cells planned so far, each set of objectives counted apart

 private:
  // Quantity, goal and the weight's bits: a key that orders every weight, NaN too.
  using Terms = std::vector<std::tuple<int, int, std::uint64_t>>;
  using Key = std::tuple<int, int, Terms>;
  std::optional<planner::StrikeVector> plan_cell(
      std::pair<int, int> cell, const std::vector<planner::Objective>& objectives) const;

  planner::StrikeModel model_;
  planner::PlannerOptions options_;
  double cell_;  // the cell size asked for [m]
  // The grid, derived once from the cell size: nx_ × ny_ cells of wx_ × wy_ [m].
  int nx_;
  int ny_;
  double wx_;
  double wy_;
  mutable std::mutex mutex_;
  std::map<Key, std::optional<planner::StrikeVector>> entries_;
};

}  // namespace pingpong::match
