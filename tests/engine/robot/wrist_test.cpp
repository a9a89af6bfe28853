// The wrist robot's two rotary axes (MODEL §8, issue 15): the face's normal, the named robots,
// the rest-to-rest moves and their limits against hand-derived values, rule 5's wrist check, and
// the wrist's motion planned and sampled with the linear axes.
#include "engine/robot/wrist_motion.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/robot/actuator.hpp"
#include "engine/robot/motion.hpp"

namespace pingpong::robot {
namespace {

constexpr double kDeg = kDegree;

TEST(RacketNormal, HandValues) {
  EXPECT_EQ(racket_normal(0.0, 0.0), Vec3::UnitY());  // exactly the paper's racket
  const Vec3 yaw = racket_normal(30 * kDeg, 0.0);
  EXPECT_NEAR(yaw.x(), 0.5, 1e-15);
  EXPECT_NEAR(yaw.y(), std::sqrt(3.0) / 2, 1e-15);
  EXPECT_NEAR(yaw.z(), 0.0, 1e-15);
  const Vec3 pitch = racket_normal(0.0, 30 * kDeg);
  EXPECT_NEAR(pitch.x(), 0.0, 1e-15);
  EXPECT_NEAR(pitch.y(), std::sqrt(3.0) / 2, 1e-15);
  EXPECT_NEAR(pitch.z(), 0.5, 1e-15);
  // Both: (sin ψ cos θ, cos ψ cos θ, sin θ), a unit vector.
  const Vec3 both = racket_normal(-20 * kDeg, 10 * kDeg);
  EXPECT_NEAR(both.x(), std::sin(-20 * kDeg) * std::cos(10 * kDeg), 1e-15);
  EXPECT_NEAR(both.y(), std::cos(-20 * kDeg) * std::cos(10 * kDeg), 1e-15);
  EXPECT_NEAR(both.z(), std::sin(10 * kDeg), 1e-15);
  EXPECT_NEAR(both.norm(), 1.0, 1e-15);
}

TEST(NamedRobots, PaperAndWrist) {
  RobotModel m;
  ASSERT_TRUE(robot_by_name("paper", &m));
  EXPECT_FALSE(m.has_wrist);
  ASSERT_TRUE(robot_by_name("wrist", &m));
  EXPECT_TRUE(m.has_wrist);
  EXPECT_NEAR(m.wrist.yaw.limit, 30 * kDeg, 1e-15);
  EXPECT_NEAR(m.wrist.pitch.limit, 30 * kDeg, 1e-15);
  EXPECT_EQ(m.wrist.yaw.max_rate, 10.0);
  EXPECT_EQ(m.wrist.yaw.max_acceleration, 150.0);
  EXPECT_EQ(m.wrist.yaw.error, 0.005);
  EXPECT_EQ(m.wrist.settle_time, 0.020);
  EXPECT_FALSE(robot_by_name("scara", &m));
}

TEST(RotaryMove, TriangleAndTrapezoidTimes) {
  RotaryAxis a;  // 10 rad/s, 150 rad/s²: a 30° move never reaches the rate limit (ω²/α = 0.667)
  EXPECT_NEAR(rotary_move_time(a, 30 * kDeg), 2.0 * std::sqrt(30 * kDeg / 150.0), 1e-15);
  EXPECT_EQ(rotary_move_time(a, 0.0), 0.0);
  a.max_rate = 2.0;
  a.max_acceleration = 1000.0;  // ω²/α = 0.004 < 0.5236: a trapezoid, d/ω + ω/α
  EXPECT_NEAR(rotary_move_time(a, 30 * kDeg), 30 * kDeg / 2.0 + 2.0 / 1000.0, 1e-15);
  EXPECT_NEAR(rotary_move_time(a, -30 * kDeg), rotary_move_time(a, 30 * kDeg), 0.0);
}

TEST(CheckWrist, LimitsNamedWithHandViolations) {
  Wrist w;
  const double d = 30 * kDeg;
  // In time: the 30° triangle takes 0.1182 s.
  EXPECT_TRUE(check_wrist(w, Vec2::Zero(), Vec2(d, 0.0), 0.12).feasible);
  // Too soon: the least peak acceleration is 4d/t² = 209.4 rad/s² over 150.
  Feasibility f = check_wrist(w, Vec2::Zero(), Vec2(d, 0.0), 0.1);
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.axis, kYawAxis);
  EXPECT_EQ(f.limit, Limit::kAcceleration);
  EXPECT_NEAR(f.violation, 4.0 * d / 0.01 - 150.0, 1e-9);
  // The pitch is checked after the yaw, with its own limits.
  f = check_wrist(w, Vec2::Zero(), Vec2(0.0, -d), 0.1);
  EXPECT_EQ(f.axis, kPitchAxis);
  // Rate-limited: ω = 2, α = 1000, 0.2 s for 30°: the least peak rate is
  // (α t − √(α²t² − 4αd)) / 2 = 2.654 rad/s.
  w.pitch.max_rate = 2.0;
  w.pitch.max_acceleration = 1000.0;
  f = check_wrist(w, Vec2::Zero(), Vec2(0.0, d), 0.2);
  EXPECT_EQ(f.axis, kPitchAxis);
  EXPECT_EQ(f.limit, Limit::kVelocity);
  EXPECT_NEAR(f.violation, 0.5 * (200.0 - std::sqrt(40000.0 - 4000.0 * d)) - 2.0, 1e-9);
  // Past the travel, from or to.
  f = check_wrist(w, Vec2(31 * kDeg, 0.0), Vec2::Zero(), 1.0);
  EXPECT_EQ(f.limit, Limit::kWorkspace);
  EXPECT_NEAR(f.violation, kDeg, 1e-12);
  f = check_wrist(w, Vec2::Zero(), Vec2(0.0, -35 * kDeg), 1.0);
  EXPECT_EQ(f.axis, kPitchAxis);
  EXPECT_EQ(f.limit, Limit::kWorkspace);
  EXPECT_NEAR(f.violation, 5 * kDeg, 1e-12);
  // No move needs no time.
  EXPECT_TRUE(check_wrist(w, Vec2(0.1, 0.2), Vec2(0.1, 0.2), -1.0).feasible);
}

TEST(CheckStrike, WristRuleFiveUsesTheSettleTime) {
  RobotModel m = wrist_robot();
  RacketState now;
  now.position = m.ready;
  const Vec3 point = m.ready;  // the linear axes need little: from the ready pose back to it
  const Vec3 velocity(0.0, 0.5, 0.0);
  // The linear axes have plenty of time; the wrist needs 0.1182 s + 20 ms settle for 30°.
  EXPECT_TRUE(check_strike(m, now, 0.0, 0.5, point, velocity, Vec2(30 * kDeg, 0.0)).feasible);
  const Feasibility f = check_strike(m, now, 0.0, 0.13, point, velocity, Vec2(30 * kDeg, 0.0));
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.axis, kYawAxis);
  EXPECT_EQ(axis_name(f.axis), "yaw");
  // The paper's robot ignores the angles.
  const Feasibility with_angles =
      check_strike(paper_robot(), now, 0.0, 0.13, point, velocity, Vec2(1.0, 1.0));
  const Feasibility without = check_strike(paper_robot(), now, 0.0, 0.13, point, velocity);
  EXPECT_EQ(with_angles.feasible, without.feasible);
  EXPECT_EQ(with_angles.axis, without.axis);
  EXPECT_EQ(axis_name(kPitchAxis), "pitch");
  EXPECT_EQ(axis_name(2), "z");
}

TEST(WristMotion, PlannedSampledAndWithinLimits) {
  RobotModel m = wrist_robot();
  RacketState now;
  now.position = m.ready;
  now.angles = Vec2(-10 * kDeg, 5 * kDeg);
  const Vec2 strike_angles(25 * kDeg, -20 * kDeg);
  const double T = 0.4;
  const MotionPlan plan =
      plan_motion(m, now, 0.1, T, Vec3(0.2, -1.1, 0.35), Vec3(0.5, 2.0, 1.0), strike_angles);
  ASSERT_TRUE(plan.feasibility.feasible);
  const Motion& motion = plan.motion;
  ASSERT_TRUE(motion.has_wrist);
  EXPECT_TRUE(check_motion(m, motion).feasible);
  Vec2 a, r;
  motion.angles_at(0.0, &a, &r);
  EXPECT_NEAR((a - now.angles).norm(), 0.0, 1e-12);
  // At rest at the strike angles from T − 20 ms through the follow-through.
  for (double t : {motion.strike_time - m.wrist.settle_time, motion.strike_time,
                   motion.stop_time}) {
    motion.angles_at(t, &a, &r);
    EXPECT_NEAR((a - strike_angles).norm(), 0.0, 1e-12) << t;
    EXPECT_EQ(r.norm(), 0.0) << t;
  }
  // Back at 0 by the ready time, at rest.
  motion.angles_at(motion.ready_time + 1e-9, &a, &r);
  EXPECT_NEAR(a.norm(), 0.0, 1e-12);
  EXPECT_EQ(r.norm(), 0.0);
  // Samples carry the angles and rates, within the limits everywhere.
  const MotionSamples s = sample_motion(motion, 0.002, true);
  ASSERT_EQ(s.angles.size(), s.times.size());
  ASSERT_EQ(s.angular_velocity.size(), s.times.size());
  for (std::size_t i = 0; i < s.times.size(); ++i) {
    EXPECT_LE(std::abs(s.angles[i][0]), m.wrist.yaw.limit + 1e-12);
    EXPECT_LE(std::abs(s.angles[i][1]), m.wrist.pitch.limit + 1e-12);
    EXPECT_LE(std::abs(s.angular_velocity[i][0]), m.wrist.yaw.max_rate + 1e-9);
    EXPECT_LE(std::abs(s.angular_velocity[i][1]), m.wrist.pitch.max_rate + 1e-9);
  }
  // The angle is the integral of the rate (trapezoid rule over the samples, to 1e-4 rad).
  double yaw = s.angles.front()[0];
  for (std::size_t i = 1; i < s.times.size(); ++i) {
    yaw += 0.5 * (s.angular_velocity[i - 1][0] + s.angular_velocity[i][0]) *
           (s.times[i] - s.times[i - 1]);
  }
  EXPECT_NEAR(yaw, s.angles.back()[0], 1e-3);
  // A check of a motion moving during the settle time fails, naming the axis.
  Motion late = motion;
  late.rotary[0] = AxisMotion{};
  late.rotary[0].count = 1;
  late.rotary[0].segments[0] = {0.0, strike_angles[0] - 0.01, 0.05, 0.0};  // still turning
  const Feasibility f = check_motion(m, late);
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.axis, kYawAxis);
}

TEST(WristMotion, PaperRobotHasNoWristMotion) {
  const RobotModel m = paper_robot();
  RacketState now;
  now.position = m.ready;
  const MotionPlan plan = plan_motion(m, now, 0.1, 0.4, Vec3(0.2, -1.1, 0.35),
                                      Vec3(0.5, 2.0, 1.0), Vec2(0.3, 0.3));
  ASSERT_TRUE(plan.feasibility.feasible);
  EXPECT_FALSE(plan.motion.has_wrist);
  const MotionSamples s = sample_motion(plan.motion);
  for (const auto& a : s.angles) EXPECT_EQ(a.norm(), 0.0);
}

TEST(Actuator, WristAddsTwoAngleDrawsAfterTheSeven) {
  ActuatorErrorModel paper{0.002, Vec3::Constant(0.05), Vec3::Constant(0.005)};
  const ActuatorErrorModel wrist = with_wrist_errors(paper, wrist_robot());
  EXPECT_TRUE(wrist.wrist);
  EXPECT_EQ(wrist.angles, Vec2(0.005, 0.005));
  EXPECT_FALSE(with_wrist_errors(paper, paper_robot()).wrist);
  Strike planned;
  planned.angles = Vec2(0.2, -0.1);
  Rng a(5), b(5);
  const Strike pa = apply(paper, a, planned);
  const Strike wa = apply(wrist, b, planned);
  EXPECT_EQ(pa.time, wa.time);  // the same first seven draws
  EXPECT_EQ(pa.velocity, wa.velocity);
  EXPECT_EQ(pa.position, wa.position);
  EXPECT_EQ(pa.angles, planned.angles);  // no wrist: angles as planned, no draws
  EXPECT_NE(wa.angles, planned.angles);
  EXPECT_LT((wa.angles - planned.angles).cwiseAbs().maxCoeff(), 6 * 0.005);
  // Two more draws consumed by the wrist.
  a.normal();
  a.normal();
  EXPECT_EQ(a.normal(), b.normal());
}

}  // namespace
}  // namespace pingpong::robot
