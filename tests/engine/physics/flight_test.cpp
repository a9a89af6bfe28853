// Tests of the two flight models (MODEL §2, §3) and their plane-crossing events (MODEL §5):
// engine/physics/linear_flight.{hpp,cpp} and engine/physics/world_flight.{hpp,cpp}.
// Every expected value comes from an independent computation (reference.hpp: a long-double
// RK4 of the ODE, brute-force scans), never from the engine's own formulas.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/physics/linear_flight.hpp"
#include "engine/physics/plane.hpp"
#include "engine/physics/types.hpp"
#include "engine/physics/world_flight.hpp"
#include "tests/engine/physics/eigen_matchers.hpp"
#include "tests/engine/physics/reference.hpp"

namespace pingpong::physics {
namespace {

using pingpong::testing::CompareMatrices;
using pingpong::testing::integrate;
using pingpong::testing::linear_accel;
using pingpong::testing::quadratic_accel;
using pingpong::testing::RefState;
using pingpong::testing::scan_root;
using pingpong::testing::to_double;
using pingpong::testing::to_ref;

using pingpong::testing::ball;

// A typical ball just after the robot's strike (bench/physics_bench.cpp uses the same one).
BallState post_strike_ball() { return ball({0.1, -1.0, 0.25}, {0.3, 6.0, 1.5}, {-50.0, 0.0, 20.0}); }

struct NamedBall {
  std::string name;
  LinearFlightParams params;
  BallState ball;
};

std::vector<NamedBall> linear_cases() {
  const LinearFlightParams def;
  LinearFlightParams no_drag;
  no_drag.kv = 0.0;
  const double s = 2000.0 / 3.0;  // |(1, 2, −2)·s| = 2000 rad/s
  return {
      {"typical", def, post_strike_ball()},
      {"spin_+150", def, ball({-0.3, -1.2, 0.1}, {1.0, 5.0, 2.0}, {150.0, 150.0, 150.0})},
      {"spin_mixed_150", def, ball({0.5, 0.8, 0.3}, {-2.0, -7.0, 4.0}, {-150.0, 150.0, -150.0})},
      {"spin_-150", def, ball({0.0, 0.0, 0.0}, {0.5, -3.0, 3.0}, {-150.0, -150.0, -150.0})},
      {"spin_2000", def, ball({0.0, -1.3, 0.2}, {0.4, 6.5, 1.0}, {s, 2.0 * s, -2.0 * s})},
      {"spin_2000_x", def, ball({0.0, -1.3, 0.2}, {0.0, 8.0, 0.5}, {-2000.0, 0.0, 0.0})},
      {"zero_spin", def, ball({0.2, -1.0, 0.3}, {-0.5, 5.0, 1.2}, Vec3::Zero())},
      {"kv0_spin", no_drag, ball({0.2, -1.0, 0.3}, {-0.5, 5.0, 1.2}, {100.0, -80.0, 60.0})},
      {"kv0_spin_2000", no_drag, ball({0.0, 0.0, 0.5}, {3.0, 1.0, -1.0}, {0.0, 0.0, 2000.0})},
  };
}

// ---------------------------------------------------------------------------------------------
// 1. The closed form against an independent numerical integration.

TEST(LinearFlightClosedForm, MatchesHighAccuracyIntegrationOverOneSecond) {
  for (const auto& c : linear_cases()) {
    SCOPED_TRACE(c.name);
    const LinearFlight flight(c.params, c.ball);
    const auto accel = linear_accel(c.params, c.ball.spin);
    RefState ref = to_ref(c.ball);
    double t_prev = 0.0;
    for (double t : {0.05, 0.25, 0.5, 0.75, 1.0}) {
      ref = integrate(accel, ref, static_cast<long double>(t - t_prev), 1e-5L);
      t_prev = t;
      const BallState s = flight.state_at(t);
      EXPECT_TRUE(CompareMatrices(s.position, to_double(ref.p), 1e-9)) << "t = " << t;
      EXPECT_TRUE(CompareMatrices(s.velocity, to_double(ref.v), 1e-8)) << "t = " << t;
      EXPECT_EQ(s.spin, c.ball.spin) << "spin is constant in flight";
      Vec3 p, v;
      flight.kinematics_at(t, &p, &v);
      EXPECT_EQ(p, s.position);
      EXPECT_EQ(v, s.velocity);
      EXPECT_EQ(flight.position_at(t), s.position);
    }
  }
}

TEST(LinearFlightClosedForm, AccelerationIsTheModelsRightHandSide) {
  for (const auto& c : linear_cases()) {
    SCOPED_TRACE(c.name);
    const LinearFlight flight(c.params, c.ball);
    const Vec3 v(1.5, -4.0, 2.5);
    const Vec3 expected = -c.params.kv * v + c.params.km * c.ball.spin.cross(v) -
                          c.params.g * Vec3::UnitZ();
    EXPECT_TRUE(CompareMatrices(flight.acceleration(v), expected, 1e-12));
  }
}

TEST(LinearFlightClosedForm, NoDragNoMagnusIsTheParabolaExactly) {
  LinearFlightParams params;
  params.kv = 0.0;
  params.km = 0.0;
  const BallState b = ball({0.3, -1.1, 0.2}, {0.7, 5.5, 2.1}, {120.0, -40.0, 300.0});
  const LinearFlight flight(params, b);
  for (double t : {1e-7, 0.01, 0.3, 0.5, 1.0, 2.5}) {
    const Vec3 p = b.position + b.velocity * t - 0.5 * params.g * t * t * Vec3::UnitZ();
    const Vec3 v = b.velocity - params.g * t * Vec3::UnitZ();
    const BallState s = flight.state_at(t);
    EXPECT_TRUE(CompareMatrices(s.position, p, 1e-12)) << "t = " << t;
    EXPECT_TRUE(CompareMatrices(s.velocity, v, 1e-12)) << "t = " << t;
  }
}

TEST(LinearFlightClosedForm, TimeZeroIsTheInitialState) {
  for (const auto& c : linear_cases()) {
    SCOPED_TRACE(c.name);
    const BallState s = LinearFlight(c.params, c.ball).state_at(0.0);
    EXPECT_TRUE(CompareMatrices(s.position, c.ball.position, 0.0));
    // v0 is split along ω̂ and recombined: rounding only.
    EXPECT_TRUE(CompareMatrices(s.velocity, c.ball.velocity, 1e-15,
                                pingpong::testing::MatrixCompareType::kRelative));
  }
}

// For tiny t the closed form's φ functions are evaluated by series: compare with the Taylor
// series of the ODE's own solution, summed term by term in long double:
// v(t) = Σ Mᵏv0·tᵏ/k! + Σ Mᵏb·tᵏ⁺¹/(k+1)!, p(t) − p0 = Σ Mᵏv0·tᵏ⁺¹/(k+1)! + Σ Mᵏb·tᵏ⁺²/(k+2)!
// (p0 = 0 so the displacement keeps its relative precision).
TEST(LinearFlightClosedForm, TinyTimesMatchTheTaylorSeries) {
  using pingpong::testing::LVec3;
  for (const auto& c : linear_cases()) {
    SCOPED_TRACE(c.name);
    BallState b = c.ball;
    b.position = Vec3::Zero();
    const LinearFlight flight(c.params, b);
    const auto accel = linear_accel(c.params, b.spin);
    auto m = [&](const LVec3& x) -> LVec3 { return -accel.kv * x + accel.km * accel.spin.cross(x); };
    for (double t : {1e-9, 1e-6, 1e-4, 1e-3}) {
      const long double tl = t;
      LVec3 mv = pingpong::testing::to_long(b.velocity);  // Mᵏ v0
      LVec3 mb = -accel.g * LVec3::UnitZ();                // Mᵏ b
      LVec3 p = LVec3::Zero(), v = LVec3::Zero();
      long double tk = 1.0L;  // tᵏ/k!
      for (int k = 0; k < 25; ++k) {
        const long double tk1 = tk * tl / (k + 1), tk2 = tk1 * tl / (k + 2);
        v += mv * tk + mb * tk1;
        p += mv * tk1 + mb * tk2;
        mv = m(mv);
        mb = m(mb);
        tk = tk1;
      }
      const BallState s = flight.state_at(t);
      // Relative to the displacement |v0|·t, and to |v|.
      EXPECT_TRUE(CompareMatrices(s.position, to_double(p), 1e-13 * b.velocity.norm() * t)) << t;
      EXPECT_TRUE(CompareMatrices(s.velocity, to_double(v), 1e-14,
                                  pingpong::testing::MatrixCompareType::kRelative)) << t;
    }
  }
}

// Across the switch between the series and the closed forms of φ1, φ2 (at some |λt| of order
// 0.2–0.5, real λ = −Kv and complex λ = −Kv + i·km|ω|) the state must be continuous and
// accurate. Probe both plausible radii on both sides.
TEST(LinearFlightClosedForm, ContinuousAndAccurateWhereTheSeriesBranchEnds) {
  for (const auto& c : linear_cases()) {
    SCOPED_TRACE(c.name);
    const LinearFlight flight(c.params, c.ball);
    const auto accel = linear_accel(c.params, c.ball.spin);
    const double lambda_c = std::hypot(c.params.kv, c.params.km * c.ball.spin.norm());
    std::vector<double> switch_times;
    for (double radius : {0.2, 0.5}) {
      if (lambda_c > 0.0) switch_times.push_back(radius / lambda_c);
      if (c.params.kv > 0.0) switch_times.push_back(radius / c.params.kv);
    }
    for (double ts : switch_times) {
      if (ts > 1.5) continue;
      for (double rel : {-1e-9, 0.0, 1e-9}) {
        const double t = ts * (1.0 + rel);
        const RefState ref = integrate(accel, to_ref(c.ball), static_cast<long double>(t), 1e-5L);
        const BallState s = flight.state_at(t);
        EXPECT_TRUE(CompareMatrices(s.position, to_double(ref.p), 1e-12)) << "t = " << t;
        EXPECT_TRUE(CompareMatrices(s.velocity, to_double(ref.v), 1e-12)) << "t = " << t;
      }
      // Continuity: across a 2e-9·ts gap, p must move by v·Δt, no jump.
      const double t_minus = ts * (1.0 - 1e-9), t_plus = ts * (1.0 + 1e-9);
      const BallState a = flight.state_at(t_minus), b = flight.state_at(t_plus);
      const Vec3 jump_p = (b.position - a.position) - 0.5 * (a.velocity + b.velocity) * (t_plus - t_minus);
      const Vec3 jump_v = (b.velocity - a.velocity) -
                          flight.acceleration(0.5 * (a.velocity + b.velocity)) * (t_plus - t_minus);
      EXPECT_TRUE(CompareMatrices(jump_p, Vec3::Zero(), 1e-13)) << "ts = " << ts;
      EXPECT_TRUE(CompareMatrices(jump_v, Vec3::Zero(), 1e-13)) << "ts = " << ts;
    }
  }
}

// A dense scan of one large-spin ball: the closed form tracks the reference everywhere in
// [0, 1] s, including every branch of the φ functions.
TEST(LinearFlightClosedForm, DenseScanAgainstIntegration) {
  const auto c = linear_cases()[4];  // spin_2000
  const LinearFlight flight(c.params, c.ball);
  const auto accel = linear_accel(c.params, c.ball.spin);
  RefState ref = to_ref(c.ball);
  const int n = 400;
  for (int k = 1; k <= n; ++k) {
    ref = integrate(accel, ref, 1.0L / n, 1e-5L);
    const double t = static_cast<double>(k) / n;
    const BallState s = flight.state_at(t);
    ASSERT_TRUE(CompareMatrices(s.position, to_double(ref.p), 1e-9)) << "t = " << t;
    ASSERT_TRUE(CompareMatrices(s.velocity, to_double(ref.v), 1e-8)) << "t = " << t;
  }
}

// Spin along the velocity with no gravity: ω × v = 0 all the way, so the spin changes nothing.
TEST(LinearFlightClosedForm, SpinAlongVelocityWithoutGravityHasNoMagnus) {
  LinearFlightParams params;
  params.g = 0.0;
  const Vec3 v0(1.0, 4.0, 2.0);
  const LinearFlight spinning(params, ball(Vec3::Zero(), v0, 300.0 * v0.normalized()));
  const LinearFlight plain(params, ball(Vec3::Zero(), v0, Vec3::Zero()));
  for (double t : {0.1, 0.5, 1.0}) {
    EXPECT_TRUE(CompareMatrices(spinning.position_at(t), plain.position_at(t), 1e-12));
    // And drag alone: p = v0 (1 − e^{−Kv t}) / Kv.
    EXPECT_TRUE(CompareMatrices(plain.position_at(t),
                                v0 * (1.0 - std::exp(-params.kv * t)) / params.kv, 1e-12));
  }
}

// ---------------------------------------------------------------------------------------------
// 2. The Magnus force's direction.

class MagnusDirection : public ::testing::Test {
 protected:
  static constexpr double kSpin = 100.0;  // [rad/s]
  static constexpr double kSpeed = 5.0;   // [m/s], along +y
  LinearFlightParams params_;
  BallState base_ = ball({0.0, -1.0, 0.5}, {0.0, kSpeed, 0.0}, Vec3::Zero());
  Vec3 displacement_vs_plain(const Vec3& spin, double t) const {
    BallState b = base_;
    b.spin = spin;
    return LinearFlight(params_, b).position_at(t) - LinearFlight(params_, base_).position_at(t);
  }
  // Small-t estimate of the Magnus displacement: ½·km·(ω × v0)·t².
  Vec3 magnus_estimate(const Vec3& spin, double t) const {
    return 0.5 * params_.km * spin.cross(base_.velocity) * t * t;
  }
};

TEST_F(MagnusDirection, TopspinDipsBelowTheSpinFreeFlight) {
  // Moving +y, topspin is ω along −x: ω × v = (−w,0,0) × (0,v,0) = (0,0,−wv), downward.
  const Vec3 spin(-kSpin, 0.0, 0.0);
  for (double t : {0.1, 0.3, 0.5}) {
    const Vec3 d = displacement_vs_plain(spin, t);
    EXPECT_LT(d.z(), -1e-3) << "t = " << t;
    EXPECT_NEAR(d.x(), 0.0, 1e-12);
  }
  const Vec3 d = displacement_vs_plain(spin, 0.01);
  EXPECT_TRUE(CompareMatrices(d, magnus_estimate(spin, 0.01), 0.02 * magnus_estimate(spin, 0.01).norm()));
  EXPECT_NEAR(magnus_estimate(spin, 0.01).z(), -0.5 * 0.008 * kSpin * kSpeed * 1e-4, 1e-15);
}

TEST_F(MagnusDirection, BackspinLiftsAboveTheSpinFreeFlight) {
  const Vec3 spin(kSpin, 0.0, 0.0);
  for (double t : {0.1, 0.3, 0.5}) {
    const Vec3 d = displacement_vs_plain(spin, t);
    EXPECT_GT(d.z(), 1e-3) << "t = " << t;
    EXPECT_NEAR(d.x(), 0.0, 1e-12);
  }
  const Vec3 d = displacement_vs_plain(spin, 0.01);
  EXPECT_TRUE(CompareMatrices(d, magnus_estimate(spin, 0.01), 0.02 * magnus_estimate(spin, 0.01).norm()));
}

TEST_F(MagnusDirection, SidespinDeflectsSideways) {
  // ω = +w ẑ (counter-clockwise seen from above), v = +y: ω × v = (−wv, 0, 0): to −x, the
  // ball's left. The opposite spin curves to +x, by the same amount.
  const Vec3 ccw(0.0, 0.0, kSpin), cw(0.0, 0.0, -kSpin);
  for (double t : {0.1, 0.3, 0.5}) {
    const Vec3 dl = displacement_vs_plain(ccw, t);
    const Vec3 dr = displacement_vs_plain(cw, t);
    EXPECT_LT(dl.x(), -1e-3) << "t = " << t;
    EXPECT_GT(dr.x(), 1e-3) << "t = " << t;
    EXPECT_NEAR(dl.x(), -dr.x(), 1e-3 * std::abs(dl.x()));
    // The sideways deflection of sidespin matches the vertical one of the same topspin
    // (to first order; gravity bends v, so only roughly).
    const Vec3 dz = displacement_vs_plain(Vec3(-kSpin, 0.0, 0.0), t);
    EXPECT_NEAR(std::abs(dl.x()), std::abs(dz.z()), 0.1 * std::abs(dz.z()));
  }
  const Vec3 d = displacement_vs_plain(ccw, 0.01);
  EXPECT_TRUE(CompareMatrices(d, magnus_estimate(ccw, 0.01), 0.02 * magnus_estimate(ccw, 0.01).norm()));
}

TEST_F(MagnusDirection, SpinFreeFlightStaysInItsVerticalPlane) {
  for (double t : {0.1, 0.5, 1.0}) {
    EXPECT_EQ(LinearFlight(params_, base_).position_at(t).x(), 0.0);
  }
}

// ---------------------------------------------------------------------------------------------
// 7. Event times of the closed form against a brute-force scan.

// f(t) for a plane with the engine's sign convention: positive before the crossing.
double plane_sign(const LinearFlight& flight, const Plane& plane, double t_begin) {
  if (plane.direction == Plane::kFalling) return 1.0;
  if (plane.direction == Plane::kRising) return -1.0;
  const BallState s = flight.state_at(t_begin);
  const double d = s.position[plane.axis] - plane.level;
  if (d != 0.0) return d > 0.0 ? 1.0 : -1.0;
  return s.velocity[plane.axis] >= 0.0 ? 1.0 : -1.0;
}

std::optional<double> reference_crossing(const LinearFlight& flight, const Plane& plane,
                                         double t_begin, double t_end) {
  const double sign = plane_sign(flight, plane, t_begin);
  auto f = [&](double t) { return sign * (flight.position_at(t)[plane.axis] - plane.level); };
  return scan_root(f, t_begin, t_end, 1e-5);
}

void expect_same_crossing(const LinearFlight& flight, const Plane& plane, double t_begin,
                          double t_end, bool expect_found) {
  const auto want = reference_crossing(flight, plane, t_begin, t_end);
  const auto got = flight.first_crossing(plane, t_begin, t_end);
  ASSERT_EQ(want.has_value(), expect_found) << "the test's own reference disagrees";
  ASSERT_EQ(got.has_value(), want.has_value())
      << "engine " << (got ? std::to_string(*got) : "none") << ", reference "
      << (want ? std::to_string(*want) : "none");
  if (!got) return;
  EXPECT_NEAR(*got, *want, 1e-9);
  EXPECT_GT(*got, t_begin);
  EXPECT_LE(*got, t_end);
}

struct PlaneCase {
  const char* name;
  Plane plane;
};

TEST(LinearFlightEvents, FirstCrossingMatchesFineScan) {
  const LinearFlightParams params;
  const std::array<PlaneCase, 7> planes{{
      {"table z=0 falling", Plane::table()},
      {"net y=0 either", Plane::net()},
      {"floor z=-0.76 falling", Plane::floor(-0.76)},
      {"z=0.3 rising", Plane{2, 0.3, Plane::kRising}},
      {"z=0.3 either", Plane{2, 0.3, Plane::kEither}},
      {"x=0.12 rising", Plane{0, 0.12, Plane::kRising}},
      {"y=0.9 rising", Plane{1, 0.9, Plane::kRising}},
  }};
  for (const auto& c : linear_cases()) {
    const LinearFlight flight(c.params, c.ball);
    for (const auto& pc : planes) {
      SCOPED_TRACE(c.name + " / " + pc.name);
      const auto want = reference_crossing(flight, pc.plane, 0.0, 3.0);
      expect_same_crossing(flight, pc.plane, 0.0, 3.0, want.has_value());
    }
  }
  // The typical post-strike ball meets every plane above.
  const LinearFlight typical(params, post_strike_ball());
  for (const auto& pc : planes) {
    SCOPED_TRACE(pc.name);
    expect_same_crossing(typical, pc.plane, 0.0, 3.0, true);
  }
}

TEST(LinearFlightEvents, ResultLiesInTheHalfOpenInterval) {
  const LinearFlight flight(LinearFlightParams{}, post_strike_ball());
  const auto t_land = reference_crossing(flight, Plane::table(), 0.0, 3.0);
  ASSERT_TRUE(t_land);
  // t_end just before the crossing: none; just after: found.
  EXPECT_FALSE(flight.first_crossing(Plane::table(), 0.0, *t_land - 1e-7));
  expect_same_crossing(flight, Plane::table(), 0.0, *t_land + 1e-7, true);
  // A window that starts after the landing: the ball is below z = 0 and never comes back.
  expect_same_crossing(flight, Plane::table(), *t_land + 1e-6, 3.0, false);
  // A window that starts mid-flight and still holds the landing.
  expect_same_crossing(flight, Plane::table(), 0.5 * *t_land, 3.0, true);
  // An empty window.
  EXPECT_FALSE(flight.first_crossing(Plane::table(), 1.0, 0.5));
}

// The landing solve's cost: a grid of 1,000 strikes (speed, lift, direction and spin varied), each
// landing found where the fine scan finds it and in at most 14 evaluations of the height (its
// conservative advancement steps, then Newton's iterations in the bracket; 12 at most and 6.9 on
// average here). Before the Newton step's convergence was judged ahead of the bracket's
// safeguard, a converged iterate at the bracket's end was sent on through ~25 bisections: 70 of
// these strikes took more than 14 evaluations, up to 38 (8.7 on average).
TEST(LinearFlightEvents, LandingSolveConvergesInFewEvaluations) {
  const LinearFlightParams params;
  int worst = 0, total = 0, solves = 0;
  for (int i = 0; i < 1000; ++i) {
    const double u = (i % 10) / 9.0, w = (i / 10 % 10) / 9.0, q = (i / 100) / 9.0;
    const BallState b = ball({0.3 * u - 0.15, -1.2 + 0.3 * w, 0.1 + 0.3 * q},
                             {1.0 * w - 0.5, 3.0 + 5.0 * u, -1.0 + 4.0 * q},
                             {-150.0 + 300.0 * q, 100.0 * u - 50.0, 200.0 * w - 100.0});
    const LinearFlight flight(params, b);
    int evaluations = -1;
    const auto got = flight.first_crossing(Plane::table(), 0.0, 3.0, &evaluations);
    const auto want = reference_crossing(flight, Plane::table(), 0.0, 3.0);
    ASSERT_EQ(got.has_value(), want.has_value()) << "strike " << i;
    if (!got) continue;
    EXPECT_NEAR(*got, *want, 1e-9) << "strike " << i;
    EXPECT_LE(evaluations, 14) << "strike " << i;
    worst = std::max(worst, evaluations);
    total += evaluations;
    ++solves;
  }
  EXPECT_GT(solves, 900);
  RecordProperty("worst_evaluations", worst);
  RecordProperty("mean_evaluations_x100", solves > 0 ? 100 * total / solves : 0);
}

TEST(LinearFlightEvents, EitherPlaneCrossedTwice) {
  // Moving +x and +y with sidespin pushing −x (km·ω_z·v_y = 16 m/s²): x peaks near 3 cm, so
  // the ball crosses x = 2 cm going out and again coming back.
  const LinearFlight flight(LinearFlightParams{},
                            ball({0.0, -1.2, 0.3}, {1.0, 5.0, 2.0}, {0.0, 0.0, 400.0}));
  const Plane plane{0, 0.02, Plane::kEither};
  const auto first = reference_crossing(flight, plane, 0.0, 1.5);
  ASSERT_TRUE(first);
  expect_same_crossing(flight, plane, 0.0, 1.5, true);
  const double t1 = *first + 1e-6;
  expect_same_crossing(flight, plane, t1, 1.5, true);
  EXPECT_GT(*flight.first_crossing(plane, t1, 1.5), *first + 0.05);
  // As directed planes: rising finds the first crossing, falling the second.
  const auto rising = flight.first_crossing(Plane{0, 0.02, Plane::kRising}, 0.0, 1.5);
  const auto falling = flight.first_crossing(Plane{0, 0.02, Plane::kFalling}, 0.0, 1.5);
  ASSERT_TRUE(rising && falling);
  EXPECT_NEAR(*rising, *first, 1e-9);
  EXPECT_NEAR(*falling, *reference_crossing(flight, plane, t1, 1.5), 1e-9);
}

// A ball that starts exactly on the plane moving away from it (a ball just after a bounce:
// z = 0, v_z > 0) must still be found when it comes back, however soon.
TEST(LinearFlightEvents, StartingOnThePlaneMovingAway) {
  const LinearFlightParams params;
  for (double vz : {0.3, 0.8, 1.5, 3.0}) {
    SCOPED_TRACE("vz = " + std::to_string(vz));
    const LinearFlight hop(params, ball({0.0, -0.5, 0.0}, {0.0, 2.0, vz}, {-30.0, 0.0, 10.0}));
    expect_same_crossing(hop, Plane::table(), 0.0, 3.0, true);
    // The same through an either-direction plane, and a rising plane from above.
    expect_same_crossing(hop, Plane{2, 0.0, Plane::kEither}, 0.0, 3.0, true);
    const LinearFlight drop(params, ball({0.0, 0.0, 1.0}, {0.0, 1.0, -vz}, {0.0, 0.0, 0.0}));
    expect_same_crossing(drop, Plane{2, 1.0, Plane::kRising}, 0.0, 3.0, false);
    // A plane just crossed, seen from the crossing: the next crossing, if any, is later.
    const auto t_land = hop.first_crossing(Plane::table(), 0.0, 3.0);
    if (t_land) {
      EXPECT_GT(*t_land, 0.05 * vz);
    }
  }
}

TEST(LinearFlightEvents, NoneWhenTheBallNeverCrosses) {
  const LinearFlight flight(LinearFlightParams{}, post_strike_ball());
  expect_same_crossing(flight, Plane{2, 2.0, Plane::kRising}, 0.0, 3.0, false);  // apex < 2 m
  expect_same_crossing(flight, Plane{0, 5.0, Plane::kEither}, 0.0, 3.0, false);
  expect_same_crossing(flight, Plane{1, -3.0, Plane::kFalling}, 0.0, 3.0, false);  // moves +y
  // The ball rises through z = 0.3 but is going up there: a falling plane z = 0.3 is met
  // only on the way down.
  const auto down = flight.first_crossing(Plane{2, 0.3, Plane::kFalling}, 0.0, 3.0);
  const auto up = flight.first_crossing(Plane{2, 0.3, Plane::kRising}, 0.0, 3.0);
  ASSERT_TRUE(down && up);
  EXPECT_GT(*down, *up + 0.1);
}

// A ball that dips below z = 0 for ~4 ms only: z0 = 0.5 mm, v_z = −0.5 m/s, and strong
// backspin (ω_x = −2000 rad/s with v_y = −10 m/s) gives an upward Magnus acceleration of
// km·ω_x·v_y = 160 m/s². Sampling every 10 ms misses the dip; the event finder must not.
TEST(LinearFlightEvents, CannotMissABriefDip) {
  const LinearFlightParams params;
  const BallState b = ball({0.0, 0.5, 0.0005}, {0.0, -10.0, -0.5}, {-2000.0, 0.0, 0.0});
  const LinearFlight flight(params, b);
  EXPECT_GT(flight.acceleration(b.velocity).z(), 140.0);
  // The reference: when the ball goes below and comes back.
  auto z = [&](double t) { return flight.position_at(t).z(); };
  const auto down = scan_root(z, 0.0, 0.1, 1e-6);
  const auto up = scan_root([&](double t) { return -z(t); }, *down + 1e-7, 0.1, 1e-6);
  ASSERT_TRUE(down && up);
  const double dip = *up - *down;
  std::printf("[ info ] dip below z = 0 from %.6f s to %.6f s (%.2f ms), lowest %.3g mm\n", *down,
              *up, 1e3 * dip, 1e3 * z(0.5 * (*down + *up)));
  EXPECT_LT(dip, 0.006);
  EXPECT_GT(dip, 0.001);
  for (int k = 0; k <= 3; ++k) ASSERT_GT(z(0.01 * k), 0.0) << "10 ms sampling must miss it";
  expect_same_crossing(flight, Plane::table(), 0.0, 1.0, true);
  EXPECT_NEAR(*flight.first_crossing(Plane::table(), 0.0, 1.0), *down, 1e-9);
  // Also from a window that begins long before the dip and ends long after.
  const auto ev = flight.first_event(std::array<Plane, 1>{Plane::table()}, 1.0);
  ASSERT_TRUE(ev);
  EXPECT_NEAR(ev->time, *down, 1e-9);
}

// A ball on the far side of a directed plane (below z = 0, for the falling table plane)
// must first come back through it; the answer is the later, falling crossing.
TEST(LinearFlightEvents, StartingOnTheFarSideOfADirectedPlane) {
  const LinearFlightParams params;
  int found = 0;
  for (double vz : {2.0, 3.0, 4.0}) {
    for (double z0 : {-0.01, -0.1, -0.3}) {
      const LinearFlight flight(params, ball({0.0, 0.0, z0}, {0.3, 1.0, vz}, {10.0, -20.0, 5.0}));
      SCOPED_TRACE("z0 = " + std::to_string(z0) + ", vz = " + std::to_string(vz));
      const auto want = reference_crossing(flight, Plane::table(), 0.0, 2.0);
      if (!want) continue;
      ++found;
      expect_same_crossing(flight, Plane::table(), 0.0, 2.0, true);
      const auto got = flight.first_crossing(Plane::table(), 0.0, 2.0);
      if (got) {
        EXPECT_LT(flight.state_at(*got).velocity.z(), 0.0) << "must be the falling crossing";
      }
    }
  }
  EXPECT_GE(found, 7);
  // Far side and never back: below z = 0 going down.
  const LinearFlight sinking(params, ball({0.0, 0.0, -0.1}, {0.0, 1.0, -1.0}, Vec3::Zero()));
  expect_same_crossing(sinking, Plane::table(), 0.0, 2.0, false);
  // Far side of a rising plane: above z = 1 m, a rising plane at 1 m is never met again.
  const LinearFlight high(params, ball({0.0, 0.0, 1.2}, {0.0, 1.0, 0.5}, Vec3::Zero()));
  expect_same_crossing(high, Plane{2, 1.0, Plane::kRising}, 0.0, 2.0, false);
}

TEST(LinearFlightEvents, FirstEventIsTheEarliestPlane) {
  const LinearFlight flight(LinearFlightParams{}, post_strike_ball());
  const std::array<Plane, 3> planes{Plane::table(), Plane::net(), Plane::floor(-0.76)};
  const auto ev = flight.first_event(planes, 3.0);
  ASSERT_TRUE(ev);
  const auto t_net = reference_crossing(flight, Plane::net(), 0.0, 3.0);
  const auto t_table = reference_crossing(flight, Plane::table(), 0.0, 3.0);
  ASSERT_TRUE(t_net && t_table);
  ASSERT_LT(*t_net, *t_table);
  EXPECT_EQ(ev->plane, 1);
  EXPECT_NEAR(ev->time, *t_net, 1e-9);
  EXPECT_TRUE(CompareMatrices(ev->state.position, flight.state_at(ev->time).position, 1e-12));
  EXPECT_NEAR(ev->state.position.y(), 0.0, 1e-8);
  // Without the net the table comes first; with a short horizon nothing does.
  const std::array<Plane, 2> no_net{Plane::floor(-0.76), Plane::table()};
  const auto land = flight.first_event(no_net, 3.0);
  ASSERT_TRUE(land);
  EXPECT_EQ(land->plane, 1);
  EXPECT_NEAR(land->time, *t_table, 1e-9);
  EXPECT_NEAR(land->state.position.z(), 0.0, 1e-8);
  EXPECT_FALSE(flight.first_event(no_net, 0.5 * *t_table));
}

// A crossing found is not found again from the state at it: a caller that restarts the flight
// there (the simulator does, after the ball passes over the net) must make progress.
TEST(LinearFlightEvents, RestartingAtACrossingDoesNotFindItAgain) {
  const LinearFlightParams params;
  int bad = 0, total = 0;
  for (int i = 0; i < 200; ++i) {
    const double u = i / 200.0;
    const BallState b = ball({0.3 * u - 0.1, -1.2, 0.25 + 0.1 * u},
                             {0.5 - u, 3.0 + 4.0 * u, 1.0 + 1.5 * std::sin(7.0 * u)},
                             {-100.0 + 150.0 * u, 30.0 * std::cos(5.0 * u), 40.0 - 60.0 * u});
    const LinearFlight flight(params, b);
    const auto t = flight.first_crossing(Plane::net(), 0.0, 2.0);
    if (!t) continue;
    ++total;
    const LinearFlight again(params, flight.state_at(*t));
    const auto t2 = again.first_crossing(Plane::net(), 0.0, 2.0);
    if (t2 && *t2 < 1e-6) {
      if (bad++ < 3) {
        ADD_FAILURE() << "case " << i << ": net crossing at " << *t << " s found again "
                      << *t2 << " s after restarting there (y = "
                      << flight.state_at(*t).position.y() << ")";
      }
    }
  }
  EXPECT_GT(total, 150);
  EXPECT_EQ(bad, 0) << bad << " of " << total << " crossings were found again on restart";
}

// ---------------------------------------------------------------------------------------------
// 8. The world's flight (quadratic drag; adaptive by default, RK4 where named; more in
//    world_flight_test.cpp).

TEST(WorldFlight, OneMillisecondStepMatchesAFineStep) {
  WorldFlightParams coarse;
  coarse.integrator = WorldFlightParams::Integrator::kRk4;  // the fixed-step reference
  WorldFlightParams fine = coarse;
  fine.step = 1e-5;
  for (const auto& c : linear_cases()) {
    SCOPED_TRACE(c.name);
    const WorldFlight a(coarse, c.ball), b(fine, c.ball);
    const auto ref = integrate(quadratic_accel(coarse, c.ball.spin), to_ref(c.ball), 1.0L, 1e-5L);
    for (double t : {0.3337, 1.0}) {
      EXPECT_TRUE(CompareMatrices(a.state_at(t).position, b.state_at(t).position, 1e-7)) << t;
      EXPECT_TRUE(CompareMatrices(a.state_at(t).velocity, b.state_at(t).velocity, 1e-6)) << t;
    }
    EXPECT_TRUE(CompareMatrices(a.state_at(1.0).position, to_double(ref.p), 1e-7));
    EXPECT_TRUE(CompareMatrices(b.state_at(1.0).position, to_double(ref.p), 1e-10));
    EXPECT_TRUE(CompareMatrices(b.state_at(1.0).velocity, to_double(ref.v), 1e-9));
    EXPECT_EQ(a.state_at(1.0).spin, c.ball.spin);
  }
}

TEST(WorldFlight, AccelerationIsTheModelsRightHandSide) {
  const WorldFlightParams params;
  const BallState b = post_strike_ball();
  const Vec3 v(1.5, -4.0, 2.5);
  const Vec3 want = -params.kd * v.norm() * v + params.km * b.spin.cross(v) - params.g * Vec3::UnitZ();
  EXPECT_TRUE(CompareMatrices(WorldFlight(params, b).acceleration(v), want, 1e-12));
}

TEST(WorldFlight, NoDragNoMagnusIsTheParabola) {
  WorldFlightParams params;
  params.kd = 0.0;
  params.km = 0.0;
  const BallState b = ball({0.3, -1.1, 0.2}, {0.7, 5.5, 2.1}, {120.0, -40.0, 300.0});
  const WorldFlight flight(params, b);
  for (double t : {0.0005, 0.0123, 0.5, 1.0}) {
    const Vec3 p = b.position + b.velocity * t - 0.5 * params.g * t * t * Vec3::UnitZ();
    const Vec3 v = b.velocity - params.g * t * Vec3::UnitZ();
    EXPECT_TRUE(CompareMatrices(flight.state_at(t).position, p, 1e-12)) << t;
    EXPECT_TRUE(CompareMatrices(flight.state_at(t).velocity, v, 1e-12)) << t;
  }
}

TEST(WorldFlight, Rk4StateAtIsStepping) {
  WorldFlightParams params;
  params.integrator = WorldFlightParams::Integrator::kRk4;
  const WorldFlight flight(params, post_strike_ball());
  BallState s = post_strike_ball();
  for (int k = 0; k < 250; ++k) s = flight.step(s, params.step);
  const BallState at = flight.state_at(0.25);
  EXPECT_TRUE(CompareMatrices(at.position, s.position, 1e-12));
  EXPECT_TRUE(CompareMatrices(at.velocity, s.velocity, 1e-12));
  const BallState part = flight.state_at(0.2504);
  const BallState by_hand = flight.step(s, 0.2504 - 0.25);
  EXPECT_TRUE(CompareMatrices(part.position, by_hand.position, 1e-12));
}

// MODEL §3: the linear model is the quadratic one linearised at about 5 m/s; over one arc
// they differ by 1–4 cm.
TEST(WorldFlight, QuadraticAndLinearModelsDifferByCentimetresOverAnArc) {
  const std::array<Plane, 1> table{Plane::table()};
  struct Arc {
    const char* name;
    BallState b;
  };
  const std::array<Arc, 4> arcs{{
      {"5 m/s strike", ball({0.1, -1.0, 0.25}, {0.3, 4.7, 1.6}, {-50.0, 0.0, 20.0})},
      {"bench strike", post_strike_ball()},
      {"5 m/s drive", ball({-0.2, -1.2, 0.3}, {0.5, 4.9, 0.8}, {-80.0, 10.0, 0.0})},
      {"5 m/s lob", ball({0.0, -1.2, 0.3}, {0.0, 3.5, 3.5}, {-20.0, 0.0, 0.0})},
  }};
  for (const auto& arc : arcs) {
    SCOPED_TRACE(arc.name);
    const auto lin = LinearFlight(LinearFlightParams{}, arc.b).first_event(table, 3.0);
    const auto world = WorldFlight(WorldFlightParams{}, arc.b).first_event(table, 3.0);
    ASSERT_TRUE(lin && world);
    const double d = (lin->state.position - world->state.position).head<2>().norm();
    std::printf("[ info ] %-13s |v0| = %.2f m/s: landing %.3f s vs %.3f s, points differ by %.2f cm\n",
                arc.name, arc.b.velocity.norm(), lin->time, world->time, 100.0 * d);
    EXPECT_GT(d, 0.002);
    EXPECT_NEAR(lin->time, world->time, 0.05);
    // A slow, high lob flies at 2–3 m/s for most of its 0.7 s, far from the 5 m/s where the
    // models agree (kd·|v| = 0.3–0.4 1/s against Kv = 0.7): there the gap is larger than §3's
    // 1–4 cm. The fast, flat arcs stay within the sane range.
    EXPECT_LT(d, std::string(arc.name) == "5 m/s lob" ? 0.25 : 0.10);
  }
}

TEST(WorldFlight, EventLocatedToAMicrosecond) {
  const WorldFlightParams params;
  struct Ev {
    const char* name;
    BallState b;
    Plane plane;
  };
  const std::array<Ev, 5> cases{{
      {"landing", post_strike_ball(), Plane::table()},
      {"net", post_strike_ball(), Plane::net()},
      {"floor", post_strike_ball(), Plane::floor(-0.76)},
      {"heavy topspin landing", ball({0.0, -1.2, 0.3}, {0.5, 7.0, 1.0}, {-150.0, 150.0, -150.0}),
       Plane::table()},
      {"rising", ball({0.0, 0.0, 0.0}, {0.0, 2.0, 3.0}, {0.0, 0.0, 0.0}), Plane{2, 0.2, Plane::kRising}},
  }};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const WorldFlight flight(params, c.b);
    const auto ev = flight.first_event(std::array<Plane, 1>{c.plane}, 3.0);
    ASSERT_TRUE(ev);
    double sign = c.plane.direction == Plane::kRising ? -1.0 : 1.0;
    if (c.plane.direction == Plane::kEither) {
      sign = c.b.position[c.plane.axis] > c.plane.level ? 1.0 : -1.0;
    }
    const auto ref = pingpong::testing::ode_crossing(quadratic_accel(params, c.b.spin), to_ref(c.b),
                                                     c.plane.axis, c.plane.level, sign, 3.0L);
    ASSERT_TRUE(ref);
    EXPECT_NEAR(ev->time, static_cast<double>(*ref), 1e-6);
    EXPECT_EQ(ev->plane, 0);
    EXPECT_NEAR(ev->state.position[c.plane.axis], c.plane.level, 1e-6 * 10.0);
    const auto t = flight.first_crossing(c.plane, 0.0, 3.0);
    ASSERT_TRUE(t);
    EXPECT_NEAR(*t, static_cast<double>(*ref), 1e-6);
    // From a later start, in the flight's own time.
    const auto t_late = flight.first_crossing(c.plane, 0.5 * *t, 3.0);
    ASSERT_TRUE(t_late);
    EXPECT_NEAR(*t_late, static_cast<double>(*ref), 1e-6);
    EXPECT_FALSE(flight.first_crossing(c.plane, 0.0, *t - 1e-5));
  }
}

TEST(WorldFlight, FirstEventIsTheEarliestPlane) {
  const WorldFlight flight(WorldFlightParams{}, post_strike_ball());
  const std::array<Plane, 3> planes{Plane::table(), Plane::net(), Plane::floor(-0.76)};
  const auto ev = flight.first_event(planes, 3.0);
  ASSERT_TRUE(ev);
  EXPECT_EQ(ev->plane, 1);
  const auto net = flight.first_crossing(Plane::net(), 0.0, 3.0);
  ASSERT_TRUE(net);
  EXPECT_NEAR(ev->time, *net, 1e-9);
  const auto linear = LinearFlight(LinearFlightParams{}, post_strike_ball()).first_event(planes, 3.0);
  ASSERT_TRUE(linear);
  EXPECT_EQ(linear->plane, ev->plane);
  EXPECT_NEAR(linear->time, ev->time, 0.01);
  EXPECT_FALSE(flight.first_event(planes, 0.5 * ev->time));
}

}  // namespace
}  // namespace pingpong::physics
