// The actuator error model (issue 4): the robot executes a planned strike a little early or late,
// a little off the planned point and velocity. Independent zero-mean normal errors with the given
// standard deviations, drawn from a seeded generator passed in, so a match replays from its seed.
#pragma once

#include "engine/planner/random.hpp"
#include "engine/robot/robot.hpp"

namespace pingpong::robot {

// Standard deviations of the execution errors (all 0: a perfect robot).
struct ActuatorErrorModel {
  double timing = 0.0;            // strike time jitter [s]
  Vec3 velocity = Vec3::Zero();   // racket velocity error at the strike, per axis [m/s]
  Vec3 position = Vec3::Zero();   // racket position error at the strike, per axis [m]
};

// The strike as executed. Always draws exactly seven standard normals from `rng`, in the order
// time, velocity x, y, z, position x, y, z (also for zero deviations), so the draws that follow
// do not depend on the model; a zero deviation leaves its component exactly as planned.
Strike apply(const ActuatorErrorModel& model, Rng& rng, const Strike& planned);

}  // namespace pingpong::robot
