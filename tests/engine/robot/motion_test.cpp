// Tests of the robot motion layer (engine/robot/motion.hpp, issue 4, MODEL §6 rule 5): the
// approach profiles against hand-worked cases and an independent reachable-set reference, the
// limits along whole motions (analytically at phase boundaries and by dense sampling), the strike
// state met at the strike time, the follow-through and the return, the refusals' axis and limit,
// check_strike against plan_motion, and the sampling.
#include "engine/robot/motion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "engine/core/random.hpp"
#include "tests/engine/physics/eigen_matchers.hpp"

namespace pingpong::robot {
namespace {

using pingpong::testing::CompareMatrices;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTol = 1e-9;

std::string describe(const Feasibility& f) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "{feasible %d, axis %d, %s, violation %.17g}",
                f.feasible ? 1 : 0, f.axis, std::string(to_string(f.limit)).c_str(), f.violation);
  return buffer;
}

RacketState at_rest(const Vec3& p) { return RacketState{p, Vec3::Zero()}; }

// A travel so large that no excursion ever leaves it: isolates speed and acceleration.
AxisLimits open_axis(double v_max = 4.0, double a_max = 40.0) {
  return AxisLimits{-1e6, 1e6, v_max, a_max};
}

// ---- An independent reference: the displacements reachable over D from v0 to v1 under
// |a| ≤ A and |v| ≤ V are the interval between the two extreme profiles: accelerate at ±A to the
// extreme coast speed (capped at V), coast, then turn to v1 at ±A. Empty when |v1 − v0| > A·D.
struct Interval {
  bool empty = true;
  double lo = 0.0, hi = 0.0;
};

double extreme_displacement(double v0, double v1, double d, double a, double v, double dir) {
  // dir = +1: the largest; dir = −1: the smallest (mirror).
  v0 *= dir;
  v1 *= dir;
  const double vc = std::min(0.5 * (v0 + v1 + a * d), v);
  const double t1 = (vc - v0) / a, t3 = (vc - v1) / a;
  const double t2 = d - t1 - t3;
  return dir * (0.5 * (v0 + vc) * t1 + vc * t2 + 0.5 * (vc + v1) * t3);
}

Interval reachable(double v0, double v1, double d, double a, double v = kInf) {
  Interval r;
  if (std::abs(v0) > v || std::abs(v1) > v || std::abs(v1 - v0) > a * d) return r;
  r.empty = false;
  r.lo = extreme_displacement(v0, v1, d, a, v, -1.0);
  r.hi = extreme_displacement(v0, v1, d, a, v, +1.0);
  return r;
}

bool contains(const Interval& r, double x) { return !r.empty && x >= r.lo && x <= r.hi; }

// ---- Random cases. A mix of feasible and infeasible strikes of every kind.
struct Case {
  RacketState now;
  double lead = 0.0, T = 0.0;
  Vec3 position, velocity;
};

Case random_case(Rng& rng, const RobotModel& model) {
  Case c;
  const Workspace& ws = model.workspace;
  for (int i = 0; i < 3; ++i) {
    c.now.position[i] = rng.uniform(ws.lower[i], ws.upper[i]);
    c.position[i] = rng.uniform(ws.lower[i], ws.upper[i]);
    c.velocity[i] = rng.uniform(-4.2, 4.2);
  }
  if (rng.uniform01() < 0.3) c.now = at_rest(model.ready);
  else if (rng.uniform01() < 0.5) c.now.velocity = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3),
                                                        rng.uniform(-3, 3));
  c.lead = rng.uniform01() < 0.5 ? 0.0 : rng.uniform(0.0, 0.3);
  c.T = rng.uniform(0.05, 0.9);
  return c;
}

// ---- Verification of a built motion, independent of how it was built.
void expect_motion_is_sound(const RobotModel& model, const Case& c, const Motion& m) {
  const double D = c.lead + c.T;
  ASSERT_EQ(m.strike_time, D);
  // The analytic check at every phase boundary and turn-around.
  const Feasibility analytic = check_motion(model, m, kTol);
  EXPECT_TRUE(analytic.feasible) << describe(analytic);

  // Starts at the racket's state now.
  Vec3 p, v, a;
  m.state_at(0.0, &p, &v, &a);
  EXPECT_TRUE(CompareMatrices(p, c.now.position, 0.0));
  EXPECT_TRUE(CompareMatrices(v, c.now.velocity, 0.0));

  for (int axis = 0; axis < 3; ++axis) {
    const AxisMotion& am = m.axes[static_cast<std::size_t>(axis)];
    ASSERT_GE(am.count, 1);
    ASSERT_LE(am.count, kMaxSegments);
    // Continuity: each segment's polynomial, run to its end, lands on the next one's start.
    for (int i = 0; i + 1 < am.count; ++i) {
      const Segment& s = am.segments[static_cast<std::size_t>(i)];
      const Segment& n = am.segments[static_cast<std::size_t>(i + 1)];
      ASSERT_LT(s.start, n.start) << "axis " << axis << " segment " << i;
      EXPECT_NEAR(s.position_after(n.start - s.start), n.position, kTol) << axis << " " << i;
      EXPECT_NEAR(s.velocity_after(n.start - s.start), n.velocity, kTol) << axis << " " << i;
    }
    // The approach, integrated from now, meets the strike state at D from the left.
    const Segment& before = am.at(std::nextafter(D, 0.0));
    EXPECT_LT(before.start, D);
    EXPECT_NEAR(before.position_after(D - before.start), c.position[axis], kTol) << axis;
    EXPECT_NEAR(before.velocity_after(D - before.start), c.velocity[axis], kTol) << axis;
  }
  // At the strike time exactly: the strike state.
  m.state_at(D, &p, &v, nullptr);
  EXPECT_TRUE(CompareMatrices(p, c.position, kTol));
  EXPECT_TRUE(CompareMatrices(v, c.velocity, kTol));
  // The follow-through ends at rest inside the workspace, at the braking distance.
  m.state_at(m.stop_time, &p, &v, nullptr);
  EXPECT_TRUE(CompareMatrices(v, Vec3::Zero(), 0.0));
  EXPECT_TRUE(CompareMatrices(p, m.stop_position, kTol));
  EXPECT_TRUE(model.workspace.contains(m.stop_position));
  for (int axis = 0; axis < 3; ++axis) {
    const double v1 = c.velocity[axis], a_max = model.max_acceleration[axis];
    EXPECT_NEAR(m.stop_position[axis], c.position[axis] + v1 * std::abs(v1) / (2 * a_max), kTol);
  }
  EXPECT_NEAR(m.stop_time - D,
              c.velocity.cwiseAbs().cwiseQuotient(model.max_acceleration).maxCoeff(), kTol);
  // Then back at the ready pose, at rest, and there for ever.
  for (const double t : {m.ready_time, m.ready_time + 1.0, m.ready_time + 100.0}) {
    m.state_at(t, &p, &v, &a);
    EXPECT_TRUE(CompareMatrices(p, model.ready, kTol));
    EXPECT_TRUE(CompareMatrices(v, Vec3::Zero(), 0.0));
    EXPECT_TRUE(CompareMatrices(a, Vec3::Zero(), 0.0));
  }
  EXPECT_GE(m.ready_time, m.stop_time);

  // Dense sampling as a cross-check of the analytic limits, through the return.
  const MotionSamples s = sample_motion(m, 1e-3, true);
  const Vec3 v_lim = model.max_velocity * (1 + kTol);
  const Vec3 a_lim = model.max_acceleration;
  for (std::size_t i = 0; i < s.times.size(); ++i) {
    ASSERT_TRUE((s.velocity[i].cwiseAbs().array() <= v_lim.array()).all())
        << "t " << s.times[i] << " v " << s.velocity[i].transpose();
    ASSERT_TRUE((s.acceleration[i].cwiseAbs().array() <= a_lim.array()).all())
        << "t " << s.times[i] << " a " << s.acceleration[i].transpose();
    ASSERT_LE(model.workspace.distance(s.position[i]), kTol)
        << "t " << s.times[i] << " p " << s.position[i].transpose();
  }
}

// ---- The approach profiles, by hand.

TEST(AxisApproach, RestToRestIsTheSymmetricBangBang) {
  // Δ = 0.5 in 1 s: A = 4Δ/D² = 2, switching at D/2.
  const AxisApproach ap = solve_axis_approach(open_axis(), 0.0, 0.0, 0.5, 0.0, 1.0);
  ASSERT_TRUE(ap.feasibility.feasible) << describe(ap.feasibility);
  EXPECT_EQ(ap.profile, Profile::kLeastAcceleration);
  EXPECT_NEAR(ap.acceleration, 2.0, 1e-12);
  EXPECT_NEAR(ap.least_acceleration, 2.0, 1e-12);
  EXPECT_NEAR(ap.phases[0].duration, 0.5, 1e-12);
  EXPECT_NEAR(ap.phases[0].acceleration, 2.0, 1e-12);
  EXPECT_NEAR(ap.phases[1].duration, 0.0, 1e-12);
  EXPECT_NEAR(ap.phases[2].duration, 0.5, 1e-12);
  EXPECT_NEAR(ap.phases[2].acceleration, -2.0, 1e-12);
  // Mirrored: the same profile backwards.
  const AxisApproach back = solve_axis_approach(open_axis(), 0.5, 0.0, 0.0, 0.0, 1.0);
  ASSERT_TRUE(back.feasibility.feasible);
  EXPECT_NEAR(back.phases[0].acceleration, -2.0, 1e-12);
  EXPECT_NEAR(back.phases[2].acceleration, 2.0, 1e-12);
}

TEST(AxisApproach, SpeedLimitMakesItCoastAtVMax) {
  // Δ = 3 in 1 s at rest both ends: the bang–bang would peak at 6 m/s (A = 12); capped at 4 m/s
  // it takes A = (16 + 16) / (2·(4 − 3)) = 16: 0.25 s up, 0.5 s at 4 m/s, 0.25 s down.
  const AxisApproach ap = solve_axis_approach(open_axis(), 0.0, 0.0, 3.0, 0.0, 1.0);
  ASSERT_TRUE(ap.feasibility.feasible) << describe(ap.feasibility);
  EXPECT_NEAR(ap.acceleration, 16.0, 1e-12);
  EXPECT_NEAR(ap.phases[0].duration, 0.25, 1e-12);
  EXPECT_NEAR(ap.phases[1].duration, 0.5, 1e-12);
  EXPECT_NEAR(ap.phases[2].duration, 0.25, 1e-12);
}

TEST(AxisApproach, AlreadyOnCourseIsAPureCoast) {
  const AxisApproach ap = solve_axis_approach(open_axis(), 0.0, 2.0, 1.0, 2.0, 0.5);
  ASSERT_TRUE(ap.feasibility.feasible);
  EXPECT_EQ(ap.acceleration, 0.0);
  EXPECT_EQ(ap.phases[1].duration, 0.5);
  EXPECT_EQ(ap.phases[0].duration + ap.phases[2].duration, 0.0);
  // Constant acceleration from v0 to v1 (E = 0): one phase.
  const AxisApproach ramp = solve_axis_approach(open_axis(), 0.0, 0.0, 0.5, 2.0, 0.5);
  ASSERT_TRUE(ramp.feasibility.feasible);
  EXPECT_NEAR(ramp.acceleration, 4.0, 1e-12);
  EXPECT_NEAR(ramp.phases[0].duration + ramp.phases[2].duration, 0.5, 1e-12);
  EXPECT_NEAR(std::min(ramp.phases[0].duration, ramp.phases[2].duration), 0.0, 1e-12);
}

TEST(AxisApproach, LeastAccelerationIsLeastAgainstTheReachableSet) {
  // Independent of the closed form: at the returned A, Δ is reachable; a little less, it is not.
  Rng rng(11);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const double v0 = rng.uniform(-4, 4), v1 = rng.uniform(-4, 4);
    const double d = rng.uniform(0.02, 1.2);
    const double delta = rng.uniform(-2.5, 2.5);
    const AxisApproach ap = solve_axis_approach(open_axis(), 0.3, v0, 0.3 + delta, v1, d);
    if (!ap.feasibility.feasible || ap.acceleration == 0.0) continue;
    ++checked;
    const double a = ap.acceleration;
    EXPECT_TRUE(contains(reachable(v0, v1, d, a * (1 + 1e-9) + 1e-12, 4.0), delta))
        << i << ": A " << a;
    EXPECT_FALSE(contains(reachable(v0, v1, d, a * (1 - 1e-6), 4.0), delta)) << i << ": A " << a;
  }
  EXPECT_GT(checked, 5000);
}

TEST(AxisApproach, VerdictAgreesWithTheReachableSet) {
  Rng rng(12);
  int feasible = 0, acceleration = 0, velocity = 0;
  for (int i = 0; i < 50000; ++i) {
    const double v0 = rng.uniform(-4, 4), v1 = rng.uniform(-4, 4);
    const double d = rng.uniform(0.02, 1.2);
    const double delta = rng.uniform(-3.0, 3.0);
    const Interval within = reachable(v0, v1, d, 40.0, 4.0);
    // Skip the knife edge, where rounding may go either way.
    if (!within.empty && (std::abs(delta - within.lo) < 1e-9 || std::abs(delta - within.hi) < 1e-9))
      continue;
    const AxisApproach ap = solve_axis_approach(open_axis(), 0.0, v0, delta, v1, d);
    ASSERT_EQ(ap.feasibility.feasible, contains(within, delta))
        << i << ": v0 " << v0 << " v1 " << v1 << " D " << d << " Δ " << delta << " "
        << describe(ap.feasibility);
    if (ap.feasibility.feasible) {
      ++feasible;
      continue;
    }
    // Acceleration when even an unlimited speed would not do; velocity otherwise.
    const bool without_speed_limit = contains(reachable(v0, v1, d, 40.0), delta);
    EXPECT_EQ(ap.feasibility.limit, without_speed_limit ? Limit::kVelocity : Limit::kAcceleration)
        << i << " " << describe(ap.feasibility);
    EXPECT_GT(ap.feasibility.violation, 0.0);
    if (ap.feasibility.limit == Limit::kAcceleration) {
      ++acceleration;
      // The violation is the extra acceleration the least profile needs.
      const double a = 40.0 + ap.feasibility.violation;
      EXPECT_TRUE(contains(reachable(v0, v1, d, a * (1 + 1e-9) + 1e-9), delta)) << i;
      EXPECT_FALSE(contains(reachable(v0, v1, d, 40.0 + 0.999 * ap.feasibility.violation), delta))
          << i;
    } else {
      ++velocity;
      // The violation is how much faster than v_max a motion within a_max would have to go.
      const double v = 4.0 + ap.feasibility.violation;
      EXPECT_TRUE(contains(reachable(v0, v1, d, 40.0, v + 1e-9), delta)) << i;
      EXPECT_FALSE(contains(reachable(v0, v1, d, 40.0, 4.0 + 0.999 * ap.feasibility.violation),
                            delta))
          << i;
    }
  }
  EXPECT_GT(feasible, 5000);
  EXPECT_GT(acceleration, 1000);
  EXPECT_GT(velocity, 1000);
}

TEST(AxisApproach, GentleOvershootFallsBackToFullAcceleration) {
  // z from 0.25 at rest up to 0.70, arriving at −2 m/s (a downward chop) in 0.5 s. The least
  // acceleration (≈16.2 m/s²) turns around 4/(2·16.2) ≈ 0.12 m above the strike, past 0.76;
  // at 40 m/s² the turn-around is 4/80 = 0.05 m above it, inside.
  const RobotModel model;
  const AxisLimits z = axis_limits(model, 2);
  const AxisApproach ap = solve_axis_approach(z, 0.25, 0.0, 0.70, -2.0, 0.5);
  ASSERT_TRUE(ap.feasibility.feasible) << describe(ap.feasibility);
  EXPECT_EQ(ap.profile, Profile::kFullAcceleration);
  EXPECT_EQ(ap.acceleration, 40.0);
  EXPECT_NEAR(ap.least_acceleration, (1.9 + std::sqrt(1.9 * 1.9 + 1.0)) / 0.25, 1e-12);
  const MotionPlan plan =
      plan_motion(model, at_rest(model.ready), 0.1, 0.4, Vec3(0.0, -1.45, 0.70),
                  Vec3(0.0, 0.0, -2.0));
  ASSERT_TRUE(plan.feasibility.feasible) << describe(plan.feasibility);
  EXPECT_EQ(plan.motion.profiles[2], Profile::kFullAcceleration);
  EXPECT_EQ(plan.motion.profiles[0], Profile::kLeastAcceleration);
  Case c{at_rest(model.ready), 0.1, 0.4, Vec3(0.0, -1.45, 0.70), Vec3(0.0, 0.0, -2.0)};
  expect_motion_is_sound(model, c, plan.motion);
  // Its highest point: 0.75.
  double highest = 0.0;
  const MotionSamples s = sample_motion(plan.motion, 1e-4);
  for (const Vec3& p : s.position) highest = std::max(highest, p.z());
  EXPECT_NEAR(highest, 0.75, 1e-6);

  // 3 cm higher, even a turn-around at a_max leaves the workspace: every motion does.
  const AxisApproach out = solve_axis_approach(z, 0.25, 0.0, 0.73, -2.0, 0.5);
  EXPECT_FALSE(out.feasibility.feasible);
  EXPECT_EQ(out.feasibility.limit, Limit::kWorkspace);
  EXPECT_NEAR(out.feasibility.violation, 0.02, 1e-12);
}

// ---- Refusals name the axis and the limit.

TEST(CheckStrike, TooFarInTheTimeIsTheAccelerationLimit) {
  // x: 0.9 m from rest to rest in 0.2 s needs A = 4·0.9/0.2² = 90 m/s² even at unlimited speed.
  const RobotModel model;
  const Feasibility f = check_strike(model, at_rest(model.ready), 0.05, 0.15,
                                     Vec3(0.9, -1.45, 0.25), Vec3::Zero());
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.axis, 0);
  EXPECT_EQ(f.limit, Limit::kAcceleration);
  EXPECT_NEAR(f.violation, 50.0, 1e-9);
}

TEST(CheckStrike, TooFarForTheSpeedLimitIsTheVelocityLimit) {
  // y: 1.4 m from rest to rest in 0.42 s: the bang–bang needs 31.7 m/s² (within a_max) but peaks
  // at 6.7 m/s; at 4 m/s it would need 57 m/s². Within 40 m/s² the least peak speed is
  // vc = (A·D − √(A²D² − 4AΔ))/2 ≈ 4.584 m/s.
  const RobotModel model;
  const Feasibility f = check_strike(model, at_rest(model.ready), 0.0, 0.42,
                                     Vec3(0.0, -0.05, 0.25), Vec3::Zero());
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.axis, 1);
  EXPECT_EQ(f.limit, Limit::kVelocity);
  const double ad = 40.0 * 0.42;
  EXPECT_NEAR(f.violation, 0.5 * (ad - std::sqrt(ad * ad - 4 * 40.0 * 1.4)) - 4.0, 1e-9);
  // Given 0.5 s it is feasible.
  EXPECT_TRUE(check_strike(model, at_rest(model.ready), 0.0, 0.5, Vec3(0.0, -0.05, 0.25),
                           Vec3::Zero())
                  .feasible);
}

TEST(CheckStrike, StrikeVelocityOverTheLimit) {
  const RobotModel model;
  const Feasibility f = check_strike(model, at_rest(model.ready), 0.1, 0.4,
                                     Vec3(0.1, -1.2, 0.3), Vec3(1.0, 2.0, 4.5));
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.axis, 2);
  EXPECT_EQ(f.limit, Limit::kVelocity);
  EXPECT_NEAR(f.violation, 0.5, 1e-12);
  // A racket already moving too fast now, on x.
  const Feasibility now = check_strike(model, RacketState{model.ready, Vec3(-4.25, 0, 0)}, 0.1,
                                       0.4, Vec3(0.1, -1.2, 0.3), Vec3(1.0, 2.0, 1.0));
  EXPECT_EQ(now.axis, 0);
  EXPECT_EQ(now.limit, Limit::kVelocity);
  EXPECT_NEAR(now.violation, 0.25, 1e-12);
}

TEST(CheckStrike, FollowThroughLeavingTheWorkspace) {
  // y: striking 10 cm from the net at +4 m/s needs 4²/(2·40) = 0.2 m to stop: 10 cm past y = 0.
  const RobotModel model;
  const Vec3 strike(0.0, -0.1, 0.3), velocity(0.0, 4.0, 0.0);
  const Feasibility f = check_strike(model, at_rest(model.ready), 0.0, 0.6, strike, velocity);
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.axis, 1);
  EXPECT_EQ(f.limit, Limit::kWorkspace);
  EXPECT_NEAR(f.violation, 0.1, 1e-12);
  // The approach alone is fine, and at 2 m/s (0.05 m to stop) the whole strike is.
  EXPECT_TRUE(solve_axis_approach(axis_limits(model, 1), -1.45, 0.0, -0.1, 4.0, 0.6)
                  .feasibility.feasible);
  EXPECT_TRUE(check_strike(model, at_rest(model.ready), 0.0, 0.6, strike, Vec3(0, 2, 0))
                  .feasible);
  // z: a downward strike 7 cm above the 5 cm floor at −3 m/s needs 9/80 = 0.1125 m.
  const Feasibility low = check_strike(model, at_rest(model.ready), 0.0, 0.5,
                                       Vec3(0.0, -1.0, 0.12), Vec3(0.0, 1.0, -3.0));
  EXPECT_EQ(low.axis, 2);
  EXPECT_EQ(low.limit, Limit::kWorkspace);
  EXPECT_NEAR(low.violation, 0.1125 - 0.07, 1e-12);
}

TEST(CheckStrike, UnavoidableOvershootFromTheStateNow) {
  // z: moving up at 3 m/s at 0.70 now: even braking at a_max it reaches 0.70 + 9/80 > 0.76.
  const RobotModel model;
  const RacketState now{Vec3(0.0, -1.45, 0.70), Vec3(0.0, 0.0, 3.0)};
  const Feasibility f =
      check_strike(model, now, 0.0, 0.6, Vec3(0.0, -1.0, 0.3), Vec3(0.0, 1.0, 0.0));
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.axis, 2);
  EXPECT_EQ(f.limit, Limit::kWorkspace);
  EXPECT_NEAR(f.violation, 0.70 + 9.0 / 80.0 - 0.76, 1e-12);
}

TEST(CheckStrike, OutsideTheWorkspaceAndNotInTheFuture) {
  const RobotModel model;
  // The strike point beyond the net line.
  Feasibility f = check_strike(model, at_rest(model.ready), 0.0, 0.5, Vec3(0.0, 0.05, 0.3),
                               Vec3::Zero());
  EXPECT_EQ(f.axis, 1);
  EXPECT_EQ(f.limit, Limit::kWorkspace);
  EXPECT_NEAR(f.violation, 0.05, 1e-12);
  // The racket now below the floor of the workspace.
  f = check_strike(model, at_rest(Vec3(0.2, -1.45, 0.0)), 0.0, 0.5, Vec3(0.0, -1.0, 0.3),
                   Vec3::Zero());
  EXPECT_EQ(f.axis, 2);
  EXPECT_EQ(f.limit, Limit::kWorkspace);
  EXPECT_NEAR(f.violation, 0.05, 1e-12);
  // A strike in the past or now.
  for (const double T : {0.0, -0.1}) {
    f = check_strike(model, at_rest(model.ready), 0.05, T - 0.05, model.ready, Vec3::Zero());
    EXPECT_FALSE(f.feasible);
    EXPECT_EQ(f.axis, -1);
    EXPECT_EQ(f.limit, Limit::kTime);
    EXPECT_NEAR(f.violation, -T, 1e-12);
  }
  // A bad ready pose in a custom model.
  RobotModel bad;
  bad.ready = Vec3(0.0, -1.7, 0.25);
  f = check_strike(bad, at_rest(Vec3(0.0, -1.45, 0.25)), 0.0, 0.5, Vec3(0.0, -1.0, 0.3),
                   Vec3::Zero());
  EXPECT_EQ(f.axis, 1);
  EXPECT_EQ(f.limit, Limit::kWorkspace);
  EXPECT_NEAR(f.violation, 0.08, 1e-12);
  // NaN is never feasible.
  f = check_strike(model, at_rest(model.ready), 0.0, 0.5,
                   Vec3(0.0, std::numeric_limits<double>::quiet_NaN(), 0.3), Vec3::Zero());
  EXPECT_FALSE(f.feasible);
}

TEST(CheckStrike, PerAxisLimitsAreConfigurable) {
  // Halving z's acceleration limit makes a strike that needs 25 m/s² on z infeasible on z.
  RobotModel model;
  const Vec3 strike(0.0, -1.45, 0.5);  // z: 0.25 m rest to rest in 0.2 s: A = 25 m/s²
  EXPECT_TRUE(check_strike(model, at_rest(model.ready), 0.0, 0.2, strike, Vec3::Zero()).feasible);
  model.max_acceleration.z() = 20.0;
  const Feasibility f = check_strike(model, at_rest(model.ready), 0.0, 0.2, strike, Vec3::Zero());
  EXPECT_EQ(f.axis, 2);
  EXPECT_EQ(f.limit, Limit::kAcceleration);
  EXPECT_NEAR(f.violation, 5.0, 1e-9);
  model.max_acceleration.z() = 40.0;
  // The bang–bang peaks at 2.5 m/s; at 1.3 m/s it would need (2·1.3²)/(2·(0.26 − 0.25)) m/s².
  model.max_velocity.z() = 1.3;
  EXPECT_EQ(check_strike(model, at_rest(model.ready), 0.0, 0.2, strike, Vec3::Zero()).limit,
            Limit::kVelocity);
}

// ---- Whole motions on a seeded random suite.

TEST(PlanMotion, RandomSuiteCheckAgreesAndMotionsAreSound) {
  const RobotModel model;
  Rng rng(2024);
  int feasible = 0, dense = 0;
  int by_limit[5] = {0, 0, 0, 0, 0};
  int full_profiles = 0;
  for (int i = 0; i < 20000; ++i) {
    const Case c = random_case(rng, model);
    const Feasibility check = check_strike(model, c.now, c.lead, c.T, c.position, c.velocity);
    const MotionPlan plan = plan_motion(model, c.now, c.lead, c.T, c.position, c.velocity);
    ASSERT_EQ(check.feasible, plan.feasibility.feasible) << i;
    ASSERT_EQ(check.axis, plan.feasibility.axis) << i;
    ASSERT_EQ(check.limit, plan.feasibility.limit) << i;
    ASSERT_EQ(check.violation, plan.feasibility.violation) << i;
    ++by_limit[static_cast<int>(check.limit)];
    if (!check.feasible) {
      EXPECT_GE(check.violation, 0.0) << i;
      continue;
    }
    ++feasible;
    for (const Profile p : plan.motion.profiles) full_profiles += p == Profile::kFullAcceleration;
    if (dense < 1500) {  // the dense cross-check on the first 1500 feasible motions
      ++dense;
      SCOPED_TRACE("case " + std::to_string(i));
      expect_motion_is_sound(model, c, plan.motion);
      if (::testing::Test::HasFailure()) return;
    } else {
      const Feasibility analytic = check_motion(model, plan.motion, kTol);
      ASSERT_TRUE(analytic.feasible) << i << " " << describe(analytic);
    }
  }
  EXPECT_GT(feasible, 3000);
  EXPECT_GT(full_profiles, 10);
  for (const Limit l : {Limit::kVelocity, Limit::kAcceleration, Limit::kWorkspace}) {
    EXPECT_GT(by_limit[static_cast<int>(l)], 300) << to_string(l);
  }
}

TEST(PlanMotion, FromTheReadyPoseToATypicalStrike) {
  // A forehand 0.55 m ahead of the ready pose, 0.4 s after the bounce, planned 0.1 s before it.
  const RobotModel model;
  const Case c{at_rest(model.ready), 0.1, 0.4, Vec3(0.3, -0.9, 0.3), Vec3(0.5, 2.0, 1.0)};
  const MotionPlan plan = plan_motion(model, c.now, c.lead, c.T, c.position, c.velocity);
  ASSERT_TRUE(plan.feasibility.feasible) << describe(plan.feasibility);
  expect_motion_is_sound(model, c, plan.motion);
  // Gentle: far below the 40 m/s² the robot could use.
  EXPECT_LT(plan.motion.approach_acceleration.maxCoeff(), 10.0);
  for (const Profile p : plan.motion.profiles) EXPECT_EQ(p, Profile::kLeastAcceleration);
  EXPECT_NEAR(plan.motion.stop_time, 0.5 + 2.0 / 40.0, 1e-12);
}

TEST(CheckMotion, CatchesAMotionOverItsLimits) {
  const RobotModel model;
  MotionPlan plan = plan_motion(model, at_rest(model.ready), 0.0, 0.5, Vec3(0.3, -0.9, 0.3),
                                Vec3(0.5, 2.0, 1.0));
  ASSERT_TRUE(plan.feasibility.feasible);
  Motion m = plan.motion;
  m.axes[1].segments[0].acceleration = 41.0;
  Feasibility f = check_motion(model, m);
  EXPECT_EQ(f.axis, 1);
  EXPECT_EQ(f.limit, Limit::kAcceleration);
  m = plan.motion;
  m.axes[0].segments[0].velocity = -4.5;
  f = check_motion(model, m);
  EXPECT_EQ(f.axis, 0);
  EXPECT_EQ(f.limit, Limit::kVelocity);
  // A turn-around inside a segment that swings out of the travel while every segment boundary
  // stays inside: at x = 1.005 moving out at 1 m/s under −40 m/s² for 50 ms, it turns at
  // 1.005 + 1/80 = 1.0175, 5 mm past the edge, and is back at 1.005 at −1 m/s.
  m = plan.motion;
  m.axes[0].count = 3;
  m.axes[0].segments[0] = Segment{0.0, 1.005, 1.0, -40.0};
  m.axes[0].segments[1] = Segment{0.05, 1.005, -1.0, 40.0};
  m.axes[0].segments[2] = Segment{0.075, 1.005 - 0.0125, 0.0, 0.0};
  f = check_motion(model, m);
  EXPECT_EQ(f.axis, 0);
  EXPECT_EQ(f.limit, Limit::kWorkspace);
  EXPECT_NEAR(f.violation, 0.005, 1e-12);
  m.axes[0].segments[0].position = 0.99;  // 1.5 cm further in: inside
  m.axes[0].segments[1].position = 0.99;
  m.axes[0].segments[2].position = 0.99 - 0.0125;
  EXPECT_TRUE(check_motion(model, m).feasible);
}

// ---- Sampling.

TEST(SampleMotion, EveryFiveMillisecondsThroughTheStrikeToRest) {
  const RobotModel model;
  const Case c{RacketState{Vec3(-0.2, -1.3, 0.3), Vec3(0.5, -0.5, 0.0)}, 0.123, 0.4567,
               Vec3(0.3, -0.9, 0.3), Vec3(0.5, 2.0, 1.0)};
  const MotionPlan plan = plan_motion(model, c.now, c.lead, c.T, c.position, c.velocity);
  ASSERT_TRUE(plan.feasibility.feasible) << describe(plan.feasibility);
  const Motion& m = plan.motion;
  const MotionSamples s = sample_motion(m);
  ASSERT_GE(s.times.size(), 3u);
  ASSERT_EQ(s.position.size(), s.times.size());
  ASSERT_EQ(s.velocity.size(), s.times.size());
  ASSERT_EQ(s.acceleration.size(), s.times.size());
  EXPECT_EQ(s.times.front(), 0.0);
  EXPECT_TRUE(CompareMatrices(s.position.front(), c.now.position, 0.0));
  EXPECT_TRUE(CompareMatrices(s.velocity.front(), c.now.velocity, 0.0));
  for (std::size_t i = 1; i < s.times.size(); ++i) {
    EXPECT_GT(s.times[i], s.times[i - 1]);
    EXPECT_LE(s.times[i] - s.times[i - 1], kMaxSampleStep + 1e-15) << i;
  }
  // A sample exactly at lead_time + T, in the strike state.
  const auto hit = std::find(s.times.begin(), s.times.end(), c.lead + c.T);
  ASSERT_NE(hit, s.times.end());
  const auto k = static_cast<std::size_t>(hit - s.times.begin());
  EXPECT_TRUE(CompareMatrices(s.position[k], c.position, kTol));
  EXPECT_TRUE(CompareMatrices(s.velocity[k], c.velocity, kTol));
  // Ends at the end of the follow-through, at rest.
  EXPECT_EQ(s.times.back(), m.stop_time);
  EXPECT_TRUE(CompareMatrices(s.velocity.back(), Vec3::Zero(), 0.0));
  EXPECT_TRUE(CompareMatrices(s.acceleration.back(), Vec3::Zero(), 0.0));
  EXPECT_TRUE(CompareMatrices(s.position.back(), m.stop_position, kTol));
  // Through the return: on to the ready pose.
  const MotionSamples r = sample_motion(m, kMaxSampleStep, true);
  EXPECT_EQ(r.times.back(), m.ready_time);
  EXPECT_TRUE(CompareMatrices(r.position.back(), model.ready, kTol));
  EXPECT_GT(r.times.size(), s.times.size());
  for (std::size_t i = 0; i < s.times.size(); ++i) ASSERT_EQ(r.times[i], s.times[i]);
}

TEST(SampleMotion, StrikeAtRestEndsAtTheStrike) {
  // No follow-through: the motion ends at rest at the strike.
  const RobotModel model;
  const MotionPlan plan = plan_motion(model, at_rest(model.ready), 0.0, 0.3,
                                      Vec3(0.1, -1.3, 0.35), Vec3::Zero());
  ASSERT_TRUE(plan.feasibility.feasible);
  EXPECT_EQ(plan.motion.stop_time, 0.3);
  const MotionSamples s = sample_motion(plan.motion);
  EXPECT_EQ(s.times.back(), 0.3);
  EXPECT_EQ(s.times.size(), 61u);  // 0.3 s in 60 steps of 5 ms
  EXPECT_TRUE(CompareMatrices(s.position.back(), Vec3(0.1, -1.3, 0.35), kTol));
}

TEST(Limit, Names) {
  EXPECT_EQ(to_string(Limit::kNone), "none");
  EXPECT_EQ(to_string(Limit::kVelocity), "velocity");
  EXPECT_EQ(to_string(Limit::kAcceleration), "acceleration");
  EXPECT_EQ(to_string(Limit::kWorkspace), "workspace");
  EXPECT_EQ(to_string(Limit::kTime), "time");
}

}  // namespace
}  // namespace pingpong::robot
