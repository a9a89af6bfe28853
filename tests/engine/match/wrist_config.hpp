// A one-game match of the wrist robot against the intermediate opponent with state sensing: the
// configuration the serve book's and the serve shelf's tests play and share books for.
#pragma once

#include <cstdint>

#include "engine/match/match.hpp"
#include "engine/robot/robot.hpp"

namespace pingpong::testing {

inline match::MatchConfig wrist_config(std::uint64_t seed) {
  match::MatchConfig c;
  c.robot = robot::wrist_robot();
  c.rules.best_of = 1;
  c.opponent = match::intermediate();
  c.sensing.mode = match::Sensing::kState;
  c.seed = seed;
  return c;
}

}  // namespace pingpong::testing
