// Plane crossings: the event interface shared by both flight models.
#pragma once

#include <optional>
#include <span>

#include "engine/physics/types.hpp"

namespace pingpong::physics {

// An axis-aligned plane `position[axis] == level`, crossed in a given direction.
struct Plane {
  enum Direction : int { kFalling = -1, kEither = 0, kRising = +1 };
  int axis = 2;            // 0 = x, 1 = y, 2 = z
  double level = 0.0;      // [m]
  Direction direction = kFalling;  // kFalling: the coordinate goes from above `level` to ≤ it

  static Plane table() { return {2, 0.0, kFalling}; }
  static Plane net() { return {1, 0.0, kEither}; }
  static Plane floor(double z = -0.76) { return {2, z, kFalling}; }
};

// The first crossing found among a set of planes.
struct Crossing {
  int plane = -1;      // index into the planes given
  double time = 0.0;   // [s], in the flight's own time (0 = its initial state)
  BallState state;     // the ball's state at `time`
};

}  // namespace pingpong::physics
