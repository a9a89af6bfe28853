// The unscented filter's sigma points flown together (issue 17): the filter's cost in a camera
// match is nearly all its 18 sigma points, each flown in RK4 steps of the world's model to the
// next bounce at every frame. Here they are flown as a batch, one coordinate of all 18 points an
// Eigen array (structure of arrays), so that every arithmetic operation works on whole vector
// registers instead of one 9-vector of mixed coordinates at a time, and the spins (constant in
// flight) are not stepped at all. Each point's arithmetic is the one the filter's single-point
// RK4 does, in the same order, so each point's path is that point flown alone, bit for bit
// (sigma_points_test).
#pragma once

#include <array>

#include <Eigen/Core>

#include "engine/physics/types.hpp"

namespace pingpong::perception {

using Vec9 = Eigen::Matrix<double, 9, 1>;  // (position, velocity, spin)

constexpr int kSigmaPoints = 18;

// `steps` RK4 steps of `h` seconds of the world's flight (ṗ = v, v̇ = −kd|v|v + km ω × v − g ẑ,
// ω̇ = 0) for each of the points.
void fly_sigma_points(const physics::WorldFlightParams& flight,
                      std::array<Vec9, kSigmaPoints>& points, int steps, double h);

}  // namespace pingpong::perception
