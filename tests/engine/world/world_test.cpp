// Tests of the world (engine/world/world.hpp, issue 5): varied coefficients, noisy sensing, and
// strikes executed in the world — the meeting with the racket actually swung, misses off the
// racket, agreement with the planner's world prediction, and what compensation buys.
#include "engine/world/world.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "bench/suite.hpp"
#include "engine/planner/compensation.hpp"
#include "engine/planner/strike_planner.hpp"

namespace pingpong::world {
namespace {

using planner::PlanRequest;
using planner::StrikePlan;

WorldCoefficients nominal_world(const planner::StrikeModel& model) {
  WorldCoefficients w;
  w.flight = model.world;
  w.table = physics::kTableContact;
  w.racket = model.racket;
  return w;
}

robot::Strike racket_of(const StrikePlan& plan, bool world_meeting_point) {
  robot::Strike s;
  s.time = plan.strike[0];
  s.position =
      world_meeting_point ? plan.compensation->world.before.position : plan.outcome.before.position;
  s.velocity = Vec3(plan.strike[1], plan.strike[2], plan.strike[3]);
  return s;
}

StrikePlan plan(const bench::SuiteCase& c, bool compensate) {
  PlanRequest request;
  request.ball = c.ball;
  request.target = c.target;
  request.options.compensate = compensate;
  return planner::plan_strike(planner::StrikeModel{}, request);
}

// A few reachable balls of the benchmark suite that the planner solves.
const std::vector<bench::SuiteCase>& cases() {
  static const std::vector<bench::SuiteCase> out = [] {
    std::vector<bench::SuiteCase> v;
    for (const auto& r : bench::make_reachable_suite(12)) {
      if (r.constructed) v.push_back(r.c);
      if (v.size() == 6) break;
    }
    return v;
  }();
  return out;
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

TEST(WorldVary, DeterministicBySeed) {
  const WorldCoefficients nominal;
  Rng a(7), b(7), c(8);
  const WorldCoefficients wa = vary(nominal, a, 0.03), wb = vary(nominal, b, 0.03),
                          wc = vary(nominal, c, 0.03);
  EXPECT_EQ(bits(wa.flight.kd), bits(wb.flight.kd));
  EXPECT_EQ(bits(wa.flight.km), bits(wb.flight.km));
  EXPECT_EQ(bits(wa.table.restitution), bits(wb.table.restitution));
  EXPECT_EQ(bits(wa.table.friction), bits(wb.table.friction));
  EXPECT_EQ(bits(wa.racket.restitution), bits(wb.racket.restitution));
  EXPECT_EQ(bits(wa.racket.friction), bits(wb.racket.friction));
  EXPECT_NE(bits(wa.flight.kd), bits(wc.flight.kd));
  // Six draws always, so what follows does not depend on the fraction.
  Rng d(7), e(7);
  vary(nominal, d, 0.0);
  vary(nominal, e, 0.05);
  EXPECT_EQ(d.next_u64(), e.next_u64());
}

TEST(WorldVary, ZeroFractionIsNominal) {
  const WorldCoefficients nominal;
  Rng rng(3);
  const WorldCoefficients w = vary(nominal, rng, 0.0);
  EXPECT_EQ(w.flight.kd, nominal.flight.kd);
  EXPECT_EQ(w.flight.km, nominal.flight.km);
  EXPECT_EQ(w.table.restitution, nominal.table.restitution);
  EXPECT_EQ(w.racket.friction, nominal.racket.friction);
  EXPECT_EQ(w.flight.step, nominal.flight.step);
}

TEST(WorldVary, WithinTheStatedSpread) {
  const WorldCoefficients nominal;
  const double f = 0.03;
  std::vector<std::vector<double>> factors(6);
  for (std::uint64_t seed = 1; seed <= 2000; ++seed) {
    Rng rng(seed);
    const WorldCoefficients w = vary(nominal, rng, f);
    const std::vector<double> q{w.flight.kd / nominal.flight.kd,
                                w.flight.km / nominal.flight.km,
                                w.table.restitution / nominal.table.restitution,
                                w.table.friction / nominal.table.friction,
                                w.racket.restitution / nominal.racket.restitution,
                                w.racket.friction / nominal.racket.friction};
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_GE(q[i], 1.0 - 3.0 * f - 1e-12);
      EXPECT_LE(q[i], 1.0 + 3.0 * f + 1e-12);
      factors[i].push_back(q[i]);
    }
    EXPECT_LE(w.table.restitution, kMaxRestitution);
    EXPECT_LE(w.racket.restitution, kMaxRestitution);
  }
  for (const auto& v : factors) {
    double mean = 0.0, var = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    for (double x : v) var += (x - mean) * (x - mean);
    const double sd = std::sqrt(var / static_cast<double>(v.size() - 1));
    EXPECT_NEAR(mean, 1.0, 0.003);
    EXPECT_NEAR(sd, f, 0.1 * f);  // the clamp at 3σ trims little
  }
  // A high nominal restitution is clamped.
  WorldCoefficients bouncy = nominal;
  bouncy.table.restitution = 0.97;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    Rng rng(seed);
    EXPECT_LE(vary(bouncy, rng, 0.03).table.restitution, kMaxRestitution);
  }
}

TEST(WorldObserve, ZeroNoiseIsIdentity) {
  BallState truth;
  truth.position = {0.1, -1.2, 0.0};
  truth.velocity = {0.5, -4.0, 2.5};
  truth.spin = {30.0, -20.0, 10.0};
  Rng rng(5), other(5);
  const BallState seen = observe(truth, SensorNoise{}, rng);
  EXPECT_EQ(seen.position, truth.position);
  EXPECT_EQ(seen.velocity, truth.velocity);
  EXPECT_EQ(seen.spin, truth.spin);
  for (int i = 0; i < 9; ++i) other.normal();  // nine draws, noise or not
  EXPECT_EQ(rng.next_u64(), other.next_u64());
}

TEST(WorldObserve, NoiseStatistics) {
  BallState truth;
  truth.position = {0.1, -1.2, 0.0};
  truth.velocity = {0.5, -4.0, 2.5};
  truth.spin = {30.0, -20.0, 10.0};
  const SensorNoise noise{0.002, 0.05, 5.0};
  Rng rng(11);
  const int n = 20000;
  Eigen::Matrix<double, 9, 1> sum = Eigen::Matrix<double, 9, 1>::Zero(), sq = sum;
  for (int k = 0; k < n; ++k) {
    const BallState s = observe(truth, noise, rng);
    Eigen::Matrix<double, 9, 1> e;
    e << s.position - truth.position, s.velocity - truth.velocity, s.spin - truth.spin;
    sum += e;
    sq += e.cwiseProduct(e);
  }
  const double sds[3] = {noise.position, noise.velocity, noise.spin};
  for (int i = 0; i < 9; ++i) {
    const double sd = sds[i / 3];
    const double mean = sum[i] / n;
    const double measured = std::sqrt(sq[i] / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 4.0 * sd / std::sqrt(static_cast<double>(n))) << i;
    EXPECT_NEAR(measured, sd, 0.03 * sd) << i;
  }
}

TEST(WorldExecute, CompensatedStrikeLandsWherePredictWorldSays) {
  const planner::StrikeModel model;
  const WorldCoefficients world = nominal_world(model);
  for (const auto& c : cases()) {
    const StrikePlan p = plan(c, true);
    ASSERT_TRUE(p.feasible);
    ASSERT_TRUE(p.compensation.has_value());
    ASSERT_TRUE(p.compensation->world.lands);
    const ExecutedStrike x = execute_strike(world, c.ball, racket_of(p, true), model.table);
    ASSERT_TRUE(x.hit) << to_string(x.miss);
    EXPECT_NEAR(x.contact_time, p.strike[0], 2e-7);
    EXPECT_LT(x.offset, 1e-5);
    ASSERT_TRUE(x.landed);
    EXPECT_NEAR((x.landing - p.compensation->world.landing).norm(), 0.0, 1e-4);
    EXPECT_LT((x.landing - c.target).norm(), 0.01);
    EXPECT_TRUE(x.on_opponent_half);
    EXPECT_NEAR(x.flight_time, p.compensation->world.flight_time, 1e-4);
    // The recorded flight's first event is the same landing on the table (the simulator's own
    // integration, so to the integrator's 1e-8 tolerance).
    ASSERT_FALSE(x.flight.events.empty());
    EXPECT_EQ(x.flight.events.front().type, physics::TrajectoryEvent::Type::kBounce);
    EXPECT_NEAR((x.flight.events.front().state.position.head<2>() - x.landing).norm(), 0.0, 1e-8);
  }
}

TEST(WorldExecute, TiltedFaceMeetsWherePredictWorldSays) {
  const planner::StrikeModel model = planner::with_robot(planner::StrikeModel{}, robot::wrist_robot());
  const WorldCoefficients world = nominal_world(model);
  int tilted = 0;
  for (const auto& c : cases()) {
    PlanRequest request;
    request.ball = c.ball;
    request.target = c.target;
    request.options.compensate = true;
    const StrikePlan p = planner::plan_strike(model, request);
    ASSERT_TRUE(p.feasible) << p.reason;
    ASSERT_TRUE(p.compensation && p.compensation->world.lands);
    robot::Strike racket = racket_of(p, true);
    racket.angles = planner::strike_angles(p.strike);
    if (racket.angles.norm() > 0.05) ++tilted;
    const ExecutedStrike x = execute_strike(world, c.ball, racket, model.table);
    ASSERT_TRUE(x.hit) << to_string(x.miss);
    EXPECT_NEAR(x.contact_time, p.strike[0], 2e-7);
    EXPECT_LT(x.offset, 1e-5);
    EXPECT_EQ(x.racket_angles, racket.angles);
    EXPECT_NEAR((x.racket_normal - robot::racket_normal(racket.angles)).norm(), 0.0, 0.0);
    ASSERT_TRUE(x.landed);
    EXPECT_NEAR((x.landing - p.compensation->world.landing).norm(), 0.0, 1e-4);
    EXPECT_LT((x.landing - c.target).norm(), 0.01);
    // Off the centre within the tilted plane: 5 cm along the face's in-plane direction (n × ẑ)
    // meets the ball 5 cm from the centre, a hit; 10 cm is off the racket (radius 7.5 cm).
    const Vec3 along = x.racket_normal.cross(Vec3::UnitZ()).normalized();
    for (const double shift : {0.05, 0.10}) {
      robot::Strike moved = racket;
      moved.position += shift * along;
      const ExecutedStrike m = execute_strike(world, c.ball, moved, model.table);
      EXPECT_NEAR(m.offset, shift, 2e-3) << shift;
      EXPECT_EQ(m.hit, shift < kRacketRadius) << shift;
    }
  }
  EXPECT_GE(tilted, 3);  // most of these strikes tilt the face
}

TEST(WorldExecute, OffsetRacketMissesOrHitsOffCentre) {
  const planner::StrikeModel model;
  const WorldCoefficients world = nominal_world(model);
  const auto& c = cases().front();
  const StrikePlan p = plan(c, true);
  ASSERT_TRUE(p.feasible);
  robot::Strike far = racket_of(p, true);
  far.position.x() += 0.10;
  const ExecutedStrike miss = execute_strike(world, c.ball, far, model.table);
  EXPECT_FALSE(miss.hit);
  EXPECT_EQ(miss.miss, Miss::kOffRacket);
  EXPECT_NEAR(miss.offset, 0.10, 1e-5);
  EXPECT_FALSE(miss.landed);
  EXPECT_TRUE(miss.flight.events.empty());

  robot::Strike near = racket_of(p, true);
  near.position.x() += 0.05;
  const ExecutedStrike off = execute_strike(world, c.ball, near, model.table);
  EXPECT_TRUE(off.hit);
  EXPECT_NEAR(off.offset, 0.05, 1e-5);
  // Off the centre the racket still strikes at the same instant with the same velocity: the
  // flat racket's rebound does not depend on where on its face the ball meets it.
  const ExecutedStrike centred = execute_strike(world, c.ball, racket_of(p, true), model.table);
  EXPECT_NEAR((off.landing - centred.landing).norm(), 0.0, 1e-9);

  // A racket the ball never reaches (beyond it, on the far side of the ball) meets nothing.
  robot::Strike behind = racket_of(p, true);
  behind.position.y() = 0.5;
  behind.velocity.y() = 0.0;
  EXPECT_EQ(execute_strike(world, c.ball, behind, model.table).miss, Miss::kNoMeeting);
}

TEST(WorldExecute, LateRacketMeetsTheBallEarlierAlongItsPath) {
  // A racket 2 ms late, moving at v_yr, is 2 ms·v_yr further back at T: the ball meets it where
  // y_b(t) = y_r(t), not at T.
  const planner::StrikeModel model;
  const WorldCoefficients world = nominal_world(model);
  const auto& c = cases().front();
  const StrikePlan p = plan(c, true);
  robot::Strike late = racket_of(p, true);
  late.time += 0.002;
  const ExecutedStrike x = execute_strike(world, c.ball, late, model.table);
  ASSERT_TRUE(x.hit);
  EXPECT_NE(x.contact_time, p.strike[0]);
  EXPECT_NEAR(x.contact_point.y(), x.racket_centre.y(), 1e-6);
}

TEST(WorldExecute, CompensationReducesTheWorldError) {
  const planner::StrikeModel model;
  const WorldCoefficients world = nominal_world(model);
  double sum_linear = 0.0, sum_compensated = 0.0;
  int fewer = 0;
  for (const auto& c : cases()) {
    const StrikePlan lin = plan(c, false), comp = plan(c, true);
    ASSERT_TRUE(lin.feasible && comp.feasible);
    const ExecutedStrike xl = execute_strike(world, c.ball, racket_of(lin, false), model.table);
    const ExecutedStrike xc = execute_strike(world, c.ball, racket_of(comp, true), model.table);
    // The linear plan's racket waits where the linear model puts the ball: it may miss.
    const double el = xl.landed ? (xl.landing - c.target).norm() : 1.0;
    ASSERT_TRUE(xc.landed);
    const double ec = (xc.landing - c.target).norm();
    sum_linear += el;
    sum_compensated += ec;
    fewer += ec < el;
  }
  EXPECT_LT(sum_compensated, 0.25 * sum_linear);
  EXPECT_GE(fewer, static_cast<int>(cases().size()) - 1);
}

TEST(WorldExecute, Deterministic) {
  const planner::StrikeModel model;
  Rng rng(99);
  const WorldCoefficients world = vary(nominal_world(model), rng, 0.03);
  const auto& c = cases().back();
  const StrikePlan p = plan(c, true);
  const ExecutedStrike a = execute_strike(world, c.ball, racket_of(p, true), model.table);
  const ExecutedStrike b = execute_strike(world, c.ball, racket_of(p, true), model.table);
  ASSERT_TRUE(a.hit);
  EXPECT_EQ(bits(a.contact_time), bits(b.contact_time));
  EXPECT_EQ(bits(a.landing.x()), bits(b.landing.x()));
  EXPECT_EQ(bits(a.landing.y()), bits(b.landing.y()));
  EXPECT_EQ(a.flight.events.size(), b.flight.events.size());
}

}  // namespace
}  // namespace pingpong::world
