#include "engine/robot/robot.hpp"

namespace pingpong::robot {

RobotModel paper_robot() { return RobotModel{}; }

RobotModel wrist_robot() {
  RobotModel m;
  m.has_wrist = true;
  return m;
}

bool robot_by_name(std::string_view name, RobotModel* out) {
  if (name == "paper") {
    *out = paper_robot();
    return true;
  }
  if (name == "wrist") {
    *out = wrist_robot();
    return true;
  }
  return false;
}

}  // namespace pingpong::robot
