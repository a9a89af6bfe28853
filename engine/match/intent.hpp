// What a playing strategy sees and decides (issue 6): the rally's context in, a shot intent out.
// The engine's rally loop only needs this interface; strategies/ implements it (Strategy derives
// from ShotChooser), so the arrows still point down: strategies → engine.
#pragma once

#include <vector>

#include "engine/physics/types.hpp"
#include "engine/core/random.hpp"
#include "engine/planner/strike.hpp"

namespace pingpong::match {

// What the strategy knows when it chooses a shot. Table frame (MODEL §1): robot at y < 0.
struct RallyContext {
  physics::BallState incoming;                              // observed, at t = 0
  physics::Vec3 opponent_position = physics::Vec3::Zero();  // where the opponent stands [m]
  int robot_points = 0, opponent_points = 0;                // in the current game
  int robot_games = 0, opponent_games = 0;
  int rally_index = 0;         // 0-based, over the match
  int strike_in_rally = 0;     // 0-based: the robot's strikes so far in this rally, its serve included
  bool robot_serving = false;  // when serving, `target` is the serve's second landing
};

// What the strategy wants from the planner: a landing point on the opponent's half and
// objective terms (at most planner::kMaxObjectives).
struct ShotIntent {
  planner::Vec2 target = planner::Vec2::Zero();  // (x, y) [m]
  std::vector<planner::Objective> objectives;
};

// Anything that turns a rally context into a shot intent. Deterministic given the generator's
// state and the context.
class ShotChooser {
 public:
  virtual ~ShotChooser();
  virtual ShotIntent choose(const RallyContext& context, Rng& rng) const = 0;
};

}  // namespace pingpong::match
