// Robot descriptions from JSON (issue 15, MODEL §8): a named robot ("paper", "wrist") or a named
// robot with overrides, and the full description back. Pure: no I/O.
//
//   "paper" | "wrist" |
//   {"base": "paper" | "wrist", "name"?: string,
//    "workspace"?: {"lower"?: [x, y, z], "upper"?: [x, y, z]},     [m]
//    "max_velocity"?: [3] [m/s], "max_acceleration"?: [3] [m/s²], "ready"?: [3] [m],
//    "wrist"?: {"yaw"?: Axis, "pitch"?: Axis, "settle_time"?: s}}   (a wrist base only)
//   Axis: {"limit"?: rad, "max_rate"?: rad/s, "max_acceleration"?: rad/s², "error"?: rad}
//
// Every error is a FieldError naming the member ("robot.wrist.yaw.limit") and the reason.
#pragma once

#include <string>

#include "engine/robot/robot.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::api {

// The robot of a request: its name (a named robot's, or a custom one's) and its model.
struct RobotChoice {
  std::string name = "paper";
  robot::RobotModel model = robot::paper_robot();
};

// The defaults: `plan` (and `simulate`) keep the paper's robot; matches, drills and the
// dashboard play the wrist (what a coach wants on the table).
inline constexpr const char* kPlanRobot = "paper";
inline constexpr const char* kMatchRobot = "wrist";
// The named robots (a request's "robot" as a string, a description's "base").
inline constexpr std::string_view kNamedRobots[] = {kPlanRobot, kMatchRobot};

// The limits a description is checked against.
inline constexpr double kMaxWristLimit = 80.0 * robot::kDegree;  // |ψ|, |θ| ≤ this [rad]
inline constexpr double kMaxSettleTime = 0.2;                    // [s]
inline constexpr double kMaxLinearVelocity = 20.0;               // [m/s]
inline constexpr double kMaxLinearAcceleration = 400.0;          // [m/s²]
inline constexpr double kMaxAngularRate = 100.0;                 // [rad/s]
inline constexpr double kMaxAngularAcceleration = 10000.0;       // [rad/s²]
inline constexpr double kMaxAngleError = 0.1;                    // σ [rad]
inline constexpr double kMaxReach = 5.0;                         // |coordinate| [m]

// A name or a description (above). FieldErrors under `field`. A custom robot is named "custom"
// unless it says otherwise; it may take a named robot's name only when it IS that robot.
RobotChoice decode_robot(const json& value, const std::string& field = "robot");
// The named robot `name` (kPlanRobot, kMatchRobot); std::invalid_argument for another name.
RobotChoice named_robot(const std::string& name);

// The full description: {"name", "base", "workspace", "max_velocity", "max_acceleration",
// "ready", "wrist"? (with a wrist)}, every field given, so decode_robot reads it back to the same
// robot.
json encode_robot(const RobotChoice& robot);
// GET /api/robots: {"robots": [description of "paper", of "wrist"], "defaults": {"plan",
// "match", "training"}}.
json encode_robot_list();

}  // namespace pingpong::api
