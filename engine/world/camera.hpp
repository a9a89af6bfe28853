// The robot's cameras (MODEL §9): the ball's centre in table coordinates every frame, each axis
// with zero-mean normal error, available to the robot a latency after it was taken. Frames start
// when the ball leaves the opponent's racket (t = 0 of its flight).
#pragma once

#include <vector>

#include "engine/physics/simulator.hpp"
#include "engine/physics/types.hpp"
#include "engine/core/random.hpp"
#include "engine/world/world.hpp"

namespace pingpong::world {

struct CameraParams {
  double rate = 200.0;     // frames per second [Hz]
  double sigma = 0.002;    // standard deviation of the position error, per axis [m]
  double latency = 0.010;  // from taking a frame to the robot having it [s]
};

// One camera frame: what the robot sees of the ball, and when.
struct Frame {
  double time_taken = 0.0;       // [s] in the flight's time (0 = the ball leaves the racket)
  double time_available = 0.0;   // time_taken + latency: the robot cannot use it earlier [s]
  Vec3 position = Vec3::Zero();  // the measured centre [m]
};

// Frames k = 0, 1, … at time_taken = k / rate, while time_taken ≤ end_time (and never after the
// trajectory ends at the net or the floor: the ball is dead), of the ball flying along
// `trajectory` (physics::simulate's output for `params`, whose model and coefficients are the
// truth). Each frame draws exactly three rng.normal()s, x then y then z, also when
// sigma = 0, so the draws that follow never depend on the values. An empty vector when rate ≤ 0.
std::vector<Frame> take_frames(const physics::Trajectory& trajectory,
                               const physics::SimulationParams& params, double end_time,
                               const CameraParams& camera, Rng& rng);

// The same for a ball leaving the opponent's racket in `initial`, flown in the world's model at
// the true `coefficients` (quadratic drag, the true table contact) through its bounces.
std::vector<Frame> take_frames(const WorldCoefficients& coefficients, const BallState& initial,
                               const physics::TableParams& table, double end_time,
                               const CameraParams& camera, Rng& rng);

// The simulation settings that fly a ball in the world at `coefficients` for `duration` seconds.
physics::SimulationParams world_simulation(const WorldCoefficients& coefficients,
                                           const physics::TableParams& table, double duration);

}  // namespace pingpong::world
