// The world's adaptive flight (engine/physics/world_flight.hpp, issue 17): Dormand–Prince 5(4)
// with error control and dense output against independent references (reference.hpp's
// long-double RK4 at 10 µs, and the same integrator at a 1e-12 tolerance), its events at grazing
// crossings, and its determinism.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <thread>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "engine/match/match.hpp"
#include "engine/physics/plane.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/physics/types.hpp"
#include "engine/physics/world_flight.hpp"
#include "tests/engine/physics/eigen_matchers.hpp"
#include "tests/engine/physics/reference.hpp"

namespace pingpong::physics {
namespace {

using pingpong::testing::CompareMatrices;
using pingpong::testing::integrate;
using pingpong::testing::quadratic_accel;
using pingpong::testing::to_double;
using pingpong::testing::to_ref;

using pingpong::testing::ball;

// Flights the world flies: strikes, a smash, a lob, spin up to 2000 rad/s, a ball falling.
std::vector<BallState> cases() {
  const double s = 2000.0 / 3.0;
  return {
      ball({0.1, -1.0, 0.25}, {0.3, 6.0, 1.5}, {-50.0, 0.0, 20.0}),
      ball({-0.3, -1.2, 0.1}, {1.0, 5.0, 2.0}, {150.0, 150.0, 150.0}),
      ball({0.5, 0.8, 0.3}, {-2.0, -7.0, 4.0}, {-150.0, 150.0, -150.0}),
      ball({0.0, -1.3, 0.2}, {0.4, 6.5, 1.0}, {s, 2.0 * s, -2.0 * s}),
      ball({0.0, -1.3, 0.2}, {0.0, 8.0, 0.5}, {-2000.0, 0.0, 0.0}),
      ball({0.0, 1.4, 0.3}, {0.2, -18.0, -1.0}, {-300.0, 0.0, 0.0}),  // a smash
      ball({0.0, -1.5, 0.1}, {0.1, 3.0, 6.0}, {80.0, 0.0, 0.0}),      // a lob
      ball({0.2, 0.0, 1.0}, Vec3::Zero(), Vec3::Zero()),              // dropped
  };
}

WorldFlightParams tight() {
  WorldFlightParams p;
  p.tolerance = 1e-12;
  return p;
}

TEST(AdaptiveWorldFlight, StatesMatchATightReferenceToAMicrometre) {
  const WorldFlightParams def;
  for (const BallState& b : cases()) {
    const WorldFlight flight(def, b);
    const WorldFlight reference(tight(), b);
    for (const double t : {0.0007, 0.0137, 0.3337, 0.7, 1.0, 1.5}) {
      SCOPED_TRACE(t);
      const BallState got = flight.state_at(t);
      const BallState want = reference.state_at(t);
      EXPECT_TRUE(CompareMatrices(got.position, want.position, 1e-6));
      EXPECT_TRUE(CompareMatrices(got.velocity, want.velocity, 1e-6));
      EXPECT_EQ(got.spin, b.spin);
      // And the independent long-double RK4 at 10 µs agrees with the reference far closer.
      const auto ref = integrate(quadratic_accel(def, b.spin), to_ref(b),
                                 static_cast<long double>(t), 1e-5L);
      EXPECT_TRUE(CompareMatrices(want.position, to_double(ref.p), 1e-9));
      EXPECT_TRUE(CompareMatrices(want.velocity, to_double(ref.v), 1e-8));
    }
  }
}

TEST(AdaptiveWorldFlight, LandingsAndBouncesMatchATightReference) {
  SimulationParams def;
  def.model = FlightModelKind::kWorld;
  SimulationParams ref = def;
  ref.world = tight();
  int events = 0;
  for (const BallState& b : cases()) {
    const Trajectory got = simulate(b, def);
    const Trajectory want = simulate(b, ref);
    ASSERT_EQ(got.events.size(), want.events.size());
    for (std::size_t i = 0; i < got.events.size(); ++i) {
      SCOPED_TRACE(i);
      EXPECT_EQ(got.events[i].type, want.events[i].type);
      EXPECT_NEAR(got.events[i].time, want.events[i].time, 2e-7);
      EXPECT_TRUE(CompareMatrices(got.events[i].state.position, want.events[i].state.position,
                                  1e-6));
      EXPECT_TRUE(CompareMatrices(got.events[i].state.velocity, want.events[i].state.velocity,
                                  1e-5));
      ++events;
    }
  }
  EXPECT_GT(events, 10);
}

// A ball whose apex rises 10 µm above a plane is above it for about 3 ms: inside one step of
// the adaptive integrator (whose steps here are 5–50 ms), so no sign change between steps shows
// it; the gap's extremum does.
// The world's steps (at most 50 ms) and the robot's model's (up to 0.2 s, examined 50 ms at a
// time) alike.
void grazes_inside_one_step(const WorldFlightParams& def) {
  const BallState b = ball({0.0, 0.0, 0.0}, {0.0, 1.0, 3.0}, Vec3::Zero());
  const WorldFlight reference(tight(), b);
  // The apex, from the tight reference: where v_z falls through 0.
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (reference.state_at(mid).velocity.z() > 0.0 ? lo : hi) = mid;
  }
  const double apex_time = lo;
  const double apex = reference.state_at(apex_time).position.z();
  const WorldFlight flight(def, b);
  (void)flight.state_at(2.0 * apex_time);
  // The step holding the apex; a plane `depth` below the apex, crossed `half` either side of
  // it, both inside that step: no sign change at the step's ends shows the crossings.
  const std::vector<double> nodes = flight.node_times();
  std::size_t k = 0;
  while (k + 1 < nodes.size() && nodes[k + 1] <= apex_time) ++k;
  ASSERT_LT(k + 1, nodes.size());
  const double room = std::min(apex_time - nodes[k], nodes[k + 1] - apex_time);
  ASSERT_GT(room, 1e-3) << "the apex is well inside a step of " << nodes[k + 1] - nodes[k] << " s";
  const double half = 0.5 * room;
  const double depth = 0.5 * kGravity * half * half;  // drag at the apex's 1 m/s changes it < 1 %
  const double level = apex - depth;
  // Rising through `level` (a kRising plane: the gap is level − z, positive below it, falling
  // through 0 on the way up): the gap dips below zero and back within the step, a minimum.
  const auto up = flight.first_crossing(Plane{2, level, Plane::kRising}, 0.0, 1.0);
  ASSERT_TRUE(up) << "the rise through the plane, inside one step";
  EXPECT_GT(*up, nodes[k]);
  EXPECT_NEAR(*up, apex_time - half, 0.05 * half);
  EXPECT_NEAR(reference.state_at(*up).position.z(), level, 1e-6);
  // Falling through `level` from below it at the start: the gap z − level is negative, rises
  // above zero at the apex and falls back, a maximum inside one step.
  const auto down = flight.first_crossing(Plane{2, level, Plane::kFalling}, 0.0, 1.0);
  ASSERT_TRUE(down) << "the fall back through the plane, inside the same step";
  EXPECT_LT(*down, nodes[k + 1]);
  EXPECT_NEAR(*down, apex_time + half, 0.05 * half);
  EXPECT_NEAR(reference.state_at(*down).position.z(), level, 1e-6);
  // A plane 10 µm above the apex is never crossed.
  EXPECT_FALSE(flight.first_crossing(Plane{2, apex + 1e-5, Plane::kRising}, 0.0, 1.0));
  EXPECT_FALSE(flight.first_crossing(Plane{2, apex + 1e-5, Plane::kFalling}, 0.0, 1.0));
}

TEST(AdaptiveWorldFlight, GrazingCrossingsInsideOneStepAreFound) {
  {
    SCOPED_TRACE("the world");
    grazes_inside_one_step(WorldFlightParams{});
  }
  SCOPED_TRACE("the robot's model");
  const WorldFlightParams model = match::planning_model(match::MatchConfig{}).world;
  ASSERT_GT(model.max_step, 0.1);
  grazes_inside_one_step(model);
}

// A moving face (the racket's): the ball's y against a plane moving towards it.
TEST(AdaptiveWorldFlight, AMovingFaceIsMetWhereTheReferenceMeetsIt) {
  const BallState b = ball({0.0, 1.0, 0.2}, {0.0, -5.0, 2.0}, {30.0, 0.0, 0.0});
  Gap face;
  face.normal = Vec3(0.0, 1.0, 0.0).normalized();  // the ball is in front (y greater)
  face.point = Vec3(0.0, -0.2, 0.0);
  face.velocity = Vec3(0.0, 1.0, 0.0);
  const std::array<Gap, 1> faces{face};
  const WorldFlight flight(WorldFlightParams{}, b);
  const auto meet = flight.first_fall(faces, 0.0, 1.0);
  ASSERT_TRUE(meet);
  const WorldFlight reference(tight(), b);
  double lo = 0.0, hi = 1.0;  // bisection on the reference: gap > 0 before
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (face.value(mid, reference.state_at(mid)) > 0.0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(meet->time, hi, 2e-7);
  EXPECT_LE(face.value(meet->time, meet->state), 0.0);
  EXPECT_NEAR(face.value(meet->time, meet->state), 0.0, 1e-6);
  // Not armed before the window opens after the meeting.
  EXPECT_FALSE(flight.first_fall(faces, meet->time + 1e-3, 1.0));
}

TEST(AdaptiveWorldFlight, TheSameStatesWhateverTheOrderOfQuestions) {
  const BallState b = cases()[3];
  const WorldFlight forward(WorldFlightParams{}, b);
  const WorldFlight backward(WorldFlightParams{}, b);
  const std::array<double, 5> times{0.01, 0.2, 0.55, 0.9, 1.3};
  std::vector<BallState> f, r(times.size());
  for (const double t : times) f.push_back(forward.state_at(t));
  for (std::size_t i = times.size(); i-- > 0;) r[i] = backward.state_at(times[i]);
  for (std::size_t i = 0; i < times.size(); ++i) {
    EXPECT_EQ(f[i].position, r[i].position) << times[i];
    EXPECT_EQ(f[i].velocity, r[i].velocity) << times[i];
  }
  // A copy answers as the original.
  const WorldFlight copy = forward;
  EXPECT_EQ(copy.state_at(0.77).position, forward.state_at(0.77).position);
  // And events do not change the states read afterwards.
  const WorldFlight with_events(WorldFlightParams{}, b);
  (void)with_events.first_event(std::array<Plane, 1>{Plane::table()}, 2.0);
  EXPECT_EQ(with_events.state_at(0.55).position, f[2].position);
}

// A flight's integration storage is reused from flights dropped before it (world_flight.cpp's
// per-thread pool): the reuse must not show. The same flight asked the same questions in a new
// thread (an empty pool) and after long flights of both integrators were made and dropped in
// this one gives the same nodes and states, bit for bit.
TEST(AdaptiveWorldFlight, ReusedStorageGivesTheSameFlight) {
  const BallState b = cases()[1];
  const std::array<double, 4> times{0.03, 0.4, 0.81, 1.2};
  auto ask = [&](const WorldFlightParams& params) {
    const WorldFlight flight(params, b);
    std::vector<BallState> states;
    for (const double t : times) states.push_back(flight.state_at(t));
    const auto land = flight.first_event(std::array<Plane, 1>{Plane::table()}, 2.0);
    return std::make_tuple(flight.node_times(), states, land ? land->time : -1.0);
  };
  WorldFlightParams rk4;
  rk4.integrator = WorldFlightParams::Integrator::kRk4;
  for (const WorldFlightParams& params : {WorldFlightParams{}, rk4}) {
    decltype(ask(params)) fresh;
    std::thread([&] { fresh = ask(params); }).join();
    for (int k = 0; k < 20; ++k) {
      // Longer flights than the one asked, of the other integrator too, dropped.
      const WorldFlight a(WorldFlightParams{}, cases()[static_cast<std::size_t>(k) % 6]);
      (void)a.state_at(3.0 + k);
      const WorldFlight r(rk4, cases()[static_cast<std::size_t>(k + 1) % 6]);
      (void)r.state_at(2.0);
    }
    const auto reused = ask(params);
    EXPECT_EQ(std::get<0>(reused), std::get<0>(fresh));
    ASSERT_EQ(std::get<1>(reused).size(), times.size());
    for (std::size_t i = 0; i < times.size(); ++i) {
      EXPECT_EQ(std::get<1>(reused)[i].position, std::get<1>(fresh)[i].position) << times[i];
      EXPECT_EQ(std::get<1>(reused)[i].velocity, std::get<1>(fresh)[i].velocity) << times[i];
    }
    EXPECT_EQ(std::get<2>(reused), std::get<2>(fresh));
    EXPECT_GT(std::get<2>(fresh), 0.0);
  }
}

// The robot's own model of the flight (match::planning_model) is integrated looser than the
// world: still within a micrometre of the tight reference, in states and landings, on the same
// flights, in far fewer steps. Measured: 8.2e-7 m, 4.0e-6 m/s, landings 3.9e-7 m and 8.3e-8 s,
// 365 steps against the world's 728.
TEST(AdaptiveWorldFlight, TheRobotsLooserModelStaysWithinAMicrometre) {
  const WorldFlightParams model = match::planning_model(match::MatchConfig{}).world;
  const WorldFlightParams world;
  EXPECT_GT(model.tolerance, world.tolerance);  // the looser setting is in force
  std::size_t model_steps = 0, world_steps = 0;
  int landings = 0;
  for (const BallState& b : cases()) {
    const WorldFlight flight(model, b);
    const WorldFlight reference(tight(), b);
    for (const double t : {0.0007, 0.0137, 0.3337, 0.7, 1.0, 1.5}) {
      SCOPED_TRACE(t);
      EXPECT_TRUE(
          CompareMatrices(flight.state_at(t).position, reference.state_at(t).position, 1e-6));
      EXPECT_TRUE(
          CompareMatrices(flight.state_at(t).velocity, reference.state_at(t).velocity, 1e-5));
    }
    const auto got = flight.first_event(std::array<Plane, 1>{Plane::table()}, 2.0);
    const auto want = reference.first_event(std::array<Plane, 1>{Plane::table()}, 2.0);
    ASSERT_EQ(got.has_value(), want.has_value());
    if (got) {
      EXPECT_TRUE(CompareMatrices(got->state.position, want->state.position, 1e-6));
      EXPECT_NEAR(got->time, want->time, 1e-6);
      ++landings;
    }
    model_steps += flight.steps();
    const WorldFlight own(world, b);
    (void)own.state_at(1.5);
    (void)own.first_event(std::array<Plane, 1>{Plane::table()}, 2.0);
    world_steps += own.steps();
  }
  EXPECT_GE(landings, 6);
  EXPECT_LT(static_cast<double>(model_steps), 0.6 * static_cast<double>(world_steps));
}

TEST(AdaptiveWorldFlight, FarFewerStepsThanTheFixedGrid) {
  const BallState b = cases()[0];
  const WorldFlight adaptive(WorldFlightParams{}, b);
  (void)adaptive.state_at(1.0);
  WorldFlightParams rk4;
  rk4.integrator = WorldFlightParams::Integrator::kRk4;
  const WorldFlight fixed(rk4, b);
  (void)fixed.state_at(1.0);
  EXPECT_NEAR(static_cast<double>(fixed.steps()), 1000.0, 1.0);
  EXPECT_LT(adaptive.steps(), 150u);
  EXPECT_GE(adaptive.steps(), 20u);  // max_step = 50 ms caps it from below
  // The two integrators agree to RK4's own error.
  EXPECT_TRUE(CompareMatrices(adaptive.state_at(1.0).position, fixed.state_at(1.0).position, 1e-7));
}

TEST(AdaptiveWorldFlight, NonFiniteStatesEndTheFlightWithoutHanging) {
  const BallState b =
      ball({0.0, 0.0, 0.3}, {std::numeric_limits<double>::quiet_NaN(), 1.0, 1.0}, Vec3::Zero());
  const WorldFlight flight(WorldFlightParams{}, b);
  EXPECT_FALSE(flight.first_event(std::array<Plane, 1>{Plane::table()}, 3.0));
  (void)flight.state_at(2.0);  // returns (the initial state): no loop
  EXPECT_EQ(flight.steps(), 0u);
  // A huge time is bounded by the integration's horizon, not integrated to.
  const WorldFlight far(WorldFlightParams{}, cases()[0]);
  const BallState late = far.state_at(1e300);
  EXPECT_TRUE(std::isfinite(late.position.z()));
}

}  // namespace
}  // namespace pingpong::physics
