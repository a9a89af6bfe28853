// The robot: a Cartesian robot carrying the racket (paper §II, MODEL §6 rules 1 and 5, §8).
// One prismatic axis per world axis, so the axes move independently, each within its own travel,
// speed and acceleration limits. The paper's robot (3-DOF) holds the racket's face normal at +ŷ;
// the wrist robot (MODEL §8) adds two rotary axes that tilt the face: yaw ψ about +z (positive
// turns the face towards +x) and pitch θ (positive turns it up). Robots are data: a RobotModel
// with or without a wrist. Every default below is MODEL.md's; every field is in SI units.
#pragma once

#include <cmath>
#include <string_view>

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

  bool operator==(const Workspace&) const = default;
};

using Vec2 = Eigen::Matrix<double, 2, 1>;

inline constexpr double kDegree = 0.017453292519943295;  // π / 180 [rad]

// One rotary axis of the wrist (MODEL §8): its travel, rate and acceleration limits, and the
// actuator's angle error when the world executes a strike.
struct RotaryAxis {
  double limit = 30.0 * kDegree;   // |angle| ≤ this [rad]
  double max_rate = 10.0;          // |ω| ≤ this [rad/s]
  double max_acceleration = 150.0; // |α| ≤ this [rad/s²]
  double error = 0.005;            // σ of the executed angle [rad]
  bool operator==(const RotaryAxis&) const = default;
};

// The wrist: yaw ψ and pitch θ of the racket's face. The wrist is at rest at its strike angles
// from `settle_time` before the strike until after the contact, so the face moves with the
// linear velocity only.
struct Wrist {
  RotaryAxis yaw;                 // ψ, about +z
  RotaryAxis pitch;               // θ, face up positive
  double settle_time = 0.020;     // at rest at the strike angles this long before T [s]
  bool operator==(const Wrist&) const = default;
};

// The robot's constant parameters (MuJoCo's Model): limits per axis, x, y, z, and the wrist.
struct RobotModel {
  Workspace workspace;                      // the axes' travel [m]
  Vec3 max_velocity{4.0, 4.0, 4.0};         // |v_i| ≤ this along the whole motion [m/s]
  Vec3 max_acceleration{40.0, 40.0, 40.0};  // |a_i| ≤ this along the whole motion [m/s²]
  Vec3 ready{0.0, -1.45, 0.25};             // the ready pose behind the end line, at rest [m]
  bool has_wrist = false;                   // false: the paper's robot (face normal +ŷ)
  Wrist wrist;                              // used only when has_wrist
  bool operator==(const RobotModel&) const = default;
};

// The two named robots: "paper" (the paper's 3-DOF robot) and "wrist" (MODEL §8 defaults).
RobotModel paper_robot();
RobotModel wrist_robot();
// The named robot, or false for an unknown name.
bool robot_by_name(std::string_view name, RobotModel* out);

// The racket face's unit normal for yaw ψ and pitch θ (MODEL §8):
// n = (sin ψ cos θ, cos ψ cos θ, sin θ); exactly +ŷ at (0, 0).
inline Vec3 racket_normal(double yaw, double pitch) {
  if (yaw == 0.0 && pitch == 0.0) return Vec3::UnitY();
  const double c = std::cos(pitch);
  return Vec3(std::sin(yaw) * c, std::cos(yaw) * c, std::sin(pitch));
}
inline Vec3 racket_normal(const Vec2& angles) { return racket_normal(angles[0], angles[1]); }

// The racket's state on the robot: its centre's position [m] and velocity [m/s], and the wrist's
// angles (ψ, θ) [rad] (at rest; always 0 for the paper's robot).
struct RacketState {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec2 angles = Vec2::Zero();
};

// A strike as the robot executes it: the racket centre at `position` with `velocity` at `time`,
// the face at `angles` (ψ, θ) [rad]. `time` is on whatever clock the caller uses (the planner's
// T, or seconds from now).
struct Strike {
  double time = 0.0;               // [s]
  Vec3 position = Vec3::Zero();    // [m]
  Vec3 velocity = Vec3::Zero();    // [m/s]
  Vec2 angles = Vec2::Zero();      // [rad]
  Vec3 normal() const { return racket_normal(angles); }
};

}  // namespace pingpong::robot
