#include "engine/robot/actuator.hpp"

namespace pingpong::robot {
namespace {

double perturb(double value, double stddev, double standard_normal) {
  return stddev == 0.0 ? value : value + stddev * standard_normal;
}

}  // namespace

Strike apply(const ActuatorErrorModel& model, Rng& rng, const Strike& planned) {
  Strike out = planned;
  out.time = perturb(planned.time, model.timing, rng.normal());
  for (int axis = 0; axis < 3; ++axis) {
    out.velocity[axis] = perturb(planned.velocity[axis], model.velocity[axis], rng.normal());
  }
  for (int axis = 0; axis < 3; ++axis) {
    out.position[axis] = perturb(planned.position[axis], model.position[axis], rng.normal());
  }
  if (model.wrist) {
    for (int k = 0; k < 2; ++k) {
      out.angles[k] = perturb(planned.angles[k], model.angles[k], rng.normal());
    }
  }
  return out;
}

}  // namespace pingpong::robot
