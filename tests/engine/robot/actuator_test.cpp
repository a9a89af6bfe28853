// Tests of the actuator error model (engine/robot/actuator.hpp): deterministic by seed, a fixed
// number of draws, zero deviations change nothing, and the errors' statistics on a large sample.
#include "engine/robot/actuator.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

namespace pingpong::robot {
namespace {

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

bool bitwise_equal(const Strike& a, const Strike& b) {
  if (bits(a.time) != bits(b.time)) return false;
  for (int i = 0; i < 3; ++i) {
    if (bits(a.position[i]) != bits(b.position[i])) return false;
    if (bits(a.velocity[i]) != bits(b.velocity[i])) return false;
  }
  return true;
}

Strike planned() {
  Strike s;
  s.time = 0.4321;
  s.position = Vec3(0.3, -0.9, 0.3);
  s.velocity = Vec3(0.5, 2.0, -1.0);
  return s;
}

ActuatorErrorModel noisy() {
  ActuatorErrorModel m;
  m.timing = 0.002;
  m.velocity = Vec3(0.05, 0.1, 0.02);
  m.position = Vec3(0.003, 0.001, 0.005);
  return m;
}

TEST(Actuator, DeterministicBySeed) {
  Rng a(42), b(42), c(43);
  bool any_difference = false;
  for (int i = 0; i < 100; ++i) {
    const Strike x = apply(noisy(), a, planned());
    const Strike y = apply(noisy(), b, planned());
    const Strike z = apply(noisy(), c, planned());
    ASSERT_TRUE(bitwise_equal(x, y)) << i;
    any_difference = any_difference || !bitwise_equal(x, z);
  }
  EXPECT_TRUE(any_difference);
}

TEST(Actuator, ZeroNoiseChangesNothingAndDrawsSevenNormals) {
  Rng rng(7), reference(7);
  const Strike out = apply(ActuatorErrorModel{}, rng, planned());
  EXPECT_TRUE(bitwise_equal(out, planned()));
  for (int i = 0; i < 7; ++i) reference.normal();
  EXPECT_EQ(rng.normal(), reference.normal());
  EXPECT_EQ(rng.next_u64(), reference.next_u64());
  // One deviation set: only that component moves, by σ times the draw of its slot (the 5th).
  ActuatorErrorModel one;
  one.position.x() = 0.01;
  Rng r1(9), r2(9);
  const Strike moved = apply(one, r1, planned());
  double draws[7];
  for (double& d : draws) d = r2.normal();
  EXPECT_EQ(moved.position.x(), planned().position.x() + 0.01 * draws[4]);
  Strike expected = planned();
  expected.position.x() = moved.position.x();
  EXPECT_TRUE(bitwise_equal(moved, expected));
}

TEST(Actuator, ErrorsHaveTheRightStandardDeviations) {
  // n = 200000: the sample mean's standard error is σ/447, the sample σ's about σ/632.
  constexpr int kN = 200000;
  const ActuatorErrorModel model = noisy();
  const Strike p = planned();
  std::array<double, 7> sigma{model.timing,      model.velocity.x(), model.velocity.y(),
                              model.velocity.z(), model.position.x(), model.position.y(),
                              model.position.z()};
  std::array<double, 7> sum{}, sum2{};
  double cross = 0.0;  // timing × velocity x, for independence
  Rng rng(2024);
  for (int i = 0; i < kN; ++i) {
    const Strike s = apply(model, rng, p);
    const std::array<double, 7> e{s.time - p.time,
                                  s.velocity.x() - p.velocity.x(),
                                  s.velocity.y() - p.velocity.y(),
                                  s.velocity.z() - p.velocity.z(),
                                  s.position.x() - p.position.x(),
                                  s.position.y() - p.position.y(),
                                  s.position.z() - p.position.z()};
    for (std::size_t k = 0; k < 7; ++k) {
      sum[k] += e[k] / sigma[k];
      sum2[k] += (e[k] / sigma[k]) * (e[k] / sigma[k]);
    }
    cross += (e[0] / sigma[0]) * (e[1] / sigma[1]);
  }
  for (std::size_t k = 0; k < 7; ++k) {
    const double mean = sum[k] / kN;
    const double sd = std::sqrt(sum2[k] / kN - mean * mean);
    EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(kN)) << "component " << k;  // 5 standard errors
    EXPECT_NEAR(sd, 1.0, 0.01) << "component " << k;                    // 6 standard errors
  }
  EXPECT_NEAR(cross / kN, 0.0, 5.0 / std::sqrt(kN));
}

}  // namespace
}  // namespace pingpong::robot
