// The actuator error model (issue 4): the robot executes a planned strike a little early or late,
// a little off the planned point and velocity. Independent zero-mean normal errors with the given
// standard deviations, drawn from a seeded generator passed in, so a match replays from its seed.
#pragma once

#include "engine/core/random.hpp"
#include "engine/robot/robot.hpp"

namespace pingpong::robot {

// Standard deviations of the execution errors (all 0: a perfect robot).
struct ActuatorErrorModel {
  double timing = 0.0;            // strike time jitter [s]
  Vec3 velocity = Vec3::Zero();   // racket velocity error at the strike, per axis [m/s]
  Vec3 position = Vec3::Zero();   // racket position error at the strike, per axis [m]
  bool wrist = false;             // the robot has a wrist: its angles get errors too
  Vec2 angles = Vec2::Zero();     // the face's angle error (ψ, θ) [rad] (robot.wrist's errors)
};

// The actuator model's angle errors from the robot's wrist (none for the paper's robot).
inline ActuatorErrorModel with_wrist_errors(ActuatorErrorModel model, const RobotModel& robot) {
  model.wrist = robot.has_wrist;
  model.angles = robot.has_wrist ? Vec2(robot.wrist.yaw.error, robot.wrist.pitch.error)
                                 : Vec2::Zero();
  return model;
}

// The strike as executed. Always draws exactly seven standard normals from `rng`, in the order
// time, velocity x, y, z, position x, y, z (also for zero deviations), so the draws that follow
// do not depend on the model, then, for a robot with a wrist (`wrist`), two more: yaw, pitch;
// a zero deviation leaves its component exactly as planned.
Strike apply(const ActuatorErrorModel& model, Rng& rng, const Strike& planned);

}  // namespace pingpong::robot
