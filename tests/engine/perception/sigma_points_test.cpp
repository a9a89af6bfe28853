// The unscented filter's sigma points flown as a batch (engine/perception/sigma_points.hpp):
// each point's path is the one a plain single-point RK4 of the world's model gives it, bit for
// bit, so the batch changes the filter's speed and nothing else.
#include <array>
#include <cstdint>

#include <gtest/gtest.h>

#include "engine/core/random.hpp"
#include "engine/perception/sigma_points.hpp"

namespace pingpong::perception {
namespace {

// One point, one RK4 step, written the plain way (the filter's own single-point form).
Vec9 derivative(const physics::WorldFlightParams& f, const Vec9& x) {
  const Eigen::Vector3d v = x.segment<3>(3), w = x.segment<3>(6);
  Vec9 d = Vec9::Zero();
  d.segment<3>(0) = v;
  d.segment<3>(3) = -f.kd * v.norm() * v + f.km * w.cross(v) + Eigen::Vector3d(0.0, 0.0, -f.g);
  return d;
}

void step(const physics::WorldFlightParams& f, Vec9& x, double h) {
  const Vec9 k1 = derivative(f, x);
  const Vec9 k2 = derivative(f, x + 0.5 * h * k1);
  const Vec9 k3 = derivative(f, x + 0.5 * h * k2);
  const Vec9 k4 = derivative(f, x + h * k3);
  x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

TEST(SigmaPoints, EachPointFliesAsItWouldAloneBitForBit) {
  Rng rng(17);
  for (int trial = 0; trial < 50; ++trial) {
    physics::WorldFlightParams f;
    f.kd = rng.uniform(0.05, 0.2);
    f.km = rng.uniform(0.0, 0.02);
    std::array<Vec9, kSigmaPoints> points;
    for (Vec9& p : points) {
      p << rng.uniform(-1, 1), rng.uniform(-1.5, 1.5), rng.uniform(0.0, 0.5), rng.uniform(-8, 8),
          rng.uniform(-8, 8), rng.uniform(-5, 5), rng.uniform(-200, 200), rng.uniform(-200, 200),
          rng.uniform(-200, 200);
    }
    if (trial == 0) points[3].segment<3>(3).setZero();  // a ball at rest: |v| = 0
    const int steps = 1 + trial % 40;
    const double h = trial % 7 == 0 ? -0.003 : 0.005;  // backwards too
    std::array<Vec9, kSigmaPoints> alone = points;
    for (Vec9& p : alone) {
      for (int k = 0; k < steps; ++k) step(f, p, h);
    }
    fly_sigma_points(f, points, steps, h);
    for (int j = 0; j < kSigmaPoints; ++j) {
      for (int i = 0; i < 9; ++i) {
        // Exactly equal values (a zero's sign aside, which == ignores).
        EXPECT_EQ(points[static_cast<std::size_t>(j)][i], alone[static_cast<std::size_t>(j)][i])
            << "trial " << trial << " point " << j << " coordinate " << i;
      }
    }
  }
}

TEST(SigmaPoints, NoStepsLeaveThePointsAsTheyAre) {
  std::array<Vec9, kSigmaPoints> points;
  for (int j = 0; j < kSigmaPoints; ++j) points[static_cast<std::size_t>(j)] = Vec9::Constant(j);
  const auto before = points;
  fly_sigma_points(physics::WorldFlightParams{}, points, 0, 0.005);
  EXPECT_EQ(points, before);
}

}  // namespace
}  // namespace pingpong::perception
