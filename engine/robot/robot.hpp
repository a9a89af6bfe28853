// The robot: a 3-DOF Cartesian robot carrying the racket (paper §II, MODEL §6 rules 1 and 5).
// One prismatic axis per world axis, so the axes move independently, each within its own travel,
// speed and acceleration limits. Every default below is MODEL.md's; every field is in SI units.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace pingpong::robot {

using Vec3 = Eigen::Vector3d;

// The racket centre's reach (MODEL §6 rule 1): the robot's half plus 25 cm beyond the table's
// edges, from 5 cm to 76 cm above the surface. The one definition of the box: the planner's
// feasibility rule 1 and the robot's travel are the same numbers.
struct Workspace {
  Vec3 lower{-1.0125, -1.62, 0.05};  // [m]
  Vec3 upper{1.0125, 0.0, 0.76};     // [m]

  bool contains(const Vec3& p) const {
    return (p.array() >= lower.array()).all() && (p.array() <= upper.array()).all();
  }
  // Euclidean distance from `p` to the box (0 inside).
  double distance(const Vec3& p) const { return (p.cwiseMax(lower).cwiseMin(upper) - p).norm(); }
  // How far coordinate `x` of axis `axis` lies outside [lower, upper] (0 inside; NaN stays NaN).
  double axis_excess(int axis, double x) const {
    if (x < lower[axis]) return lower[axis] - x;
    if (x > upper[axis]) return x - upper[axis];
    return std::isnan(x) ? x : 0.0;
  }
};

// The robot's constant parameters (MuJoCo's Model): limits per axis, x, y, z.
struct RobotModel {
  Workspace workspace;                      // the axes' travel [m]
  Vec3 max_velocity{4.0, 4.0, 4.0};         // |v_i| ≤ this along the whole motion [m/s]
  Vec3 max_acceleration{40.0, 40.0, 40.0};  // |a_i| ≤ this along the whole motion [m/s²]
  Vec3 ready{0.0, -1.45, 0.25};             // the ready pose behind the end line, at rest [m]
};

// The racket centre's state on the robot: position [m] and velocity [m/s].
struct RacketState {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
};

// A strike as the robot executes it: the racket centre at `position` with `velocity` at `time`.
// `time` is on whatever clock the caller uses (the planner's T, or seconds from now).
struct Strike {
  double time = 0.0;               // [s]
  Vec3 position = Vec3::Zero();    // [m]
  Vec3 velocity = Vec3::Zero();    // [m/s]
};

}  // namespace pingpong::robot
