// Tests of the trajectory simulator (MODEL §5): engine/physics/simulator.{hpp,cpp}.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/physics/contact.hpp"
#include "engine/physics/linear_flight.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/physics/world_flight.hpp"
#include "tests/engine/physics/eigen_matchers.hpp"
#include "tests/engine/physics/reference.hpp"

namespace pingpong::physics {
namespace {

using pingpong::testing::CompareMatrices;
using Type = TrajectoryEvent::Type;

using pingpong::testing::ball;

// A serve: struck over the robot's end, it bounces on the robot's half, clears the net and
// bounces on the opponent's half.
BallState serve() { return ball({0.1, -1.3, 0.3}, {0.0, 4.5, -1.0}, {-30.0, 0.0, 0.0}); }
// Low and slow: bounces on the robot's half and flies into the net.
BallState into_net() { return ball({0.0, -1.0, 0.1}, {0.0, 5.0, 0.2}, Vec3::Zero()); }
// Off the table's side: never touches it, falls to the floor.
BallState off_side() { return ball({0.7, -1.0, 0.2}, {1.5, 1.0, 0.5}, Vec3::Zero()); }

SimulationParams params_for(FlightModelKind model) {
  SimulationParams p;
  p.model = model;
  return p;
}

const char* name(FlightModelKind m) { return m == FlightModelKind::kWorld ? "world" : "planner"; }

// The ball's state at `local` seconds into a segment, in the simulation's own model.
BallState fly(const SimulationParams& p, const BallState& start, double local) {
  if (p.model == FlightModelKind::kWorld) return WorldFlight(p.world, start).state_at(local);
  return LinearFlight(p.linear, start).state_at(local);
}

// Independent event time of the first falling crossing of z = level from `start`: a fine scan of
// the closed form (planner) or a long-double RK4 (world).
std::optional<double> reference_fall(const SimulationParams& p, const BallState& start,
                                     double level, double t_end) {
  if (p.model == FlightModelKind::kWorld) {
    const auto t = pingpong::testing::ode_crossing(
        pingpong::testing::quadratic_accel(p.world, start.spin), pingpong::testing::to_ref(start),
        2, level, 1.0L, static_cast<long double>(t_end));
    if (!t) return std::nullopt;
    return static_cast<double>(*t);
  }
  const LinearFlight flight(p.linear, start);
  return pingpong::testing::scan_root(
      [&](double t) { return flight.position_at(t).z() - level; }, 0.0, t_end, 1e-5);
}

// Structural invariants of any trajectory.
void expect_well_formed(const Trajectory& tr, const SimulationParams& p) {
  ASSERT_FALSE(tr.segments.empty());
  EXPECT_EQ(tr.segments.front().start_time, 0.0);
  for (std::size_t i = 0; i + 1 < tr.segments.size(); ++i) {
    EXPECT_EQ(tr.segments[i].end_time, tr.segments[i + 1].start_time) << "segment " << i;
  }
  for (std::size_t i = 0; i < tr.segments.size(); ++i) {
    EXPECT_GE(tr.segments[i].end_time, tr.segments[i].start_time) << "segment " << i;
  }
  EXPECT_EQ(tr.segments.back().end_time, tr.end_time);
  for (std::size_t i = 0; i + 1 < tr.events.size(); ++i) {
    EXPECT_LT(tr.events[i].time, tr.events[i + 1].time) << "event " << i;
  }
  EXPECT_LE(tr.end_time, p.duration);
  if (!tr.ended_early) {
    EXPECT_EQ(tr.end_time, p.duration);
  }
  for (const auto& e : tr.events) {
    if (e.type == Type::kBounce) {
      EXPECT_EQ(e.state.position.z(), 0.0) << "a ball just after the bounce has z = 0";
      EXPECT_TRUE(e.on_table);
      EXPECT_TRUE(p.table.on_table(e.state.position.x(), e.state.position.y()));
      EXPECT_EQ(e.side, e.state.position.y() > 0.0 ? Side::kOpponent : Side::kRobot);
    }
  }
}

// Each test runs under a watchdog: a simulation that never ends fails instead of hanging.
class Simulator : public ::testing::TestWithParam<FlightModelKind> {
 protected:
  void SetUp() override { alarm(120); }
  void TearDown() override { alarm(0); }
};

INSTANTIATE_TEST_SUITE_P(BothModels, Simulator,
                         ::testing::Values(FlightModelKind::kPlanner, FlightModelKind::kWorld),
                         [](const auto& param_info) { return std::string(name(param_info.param)); });

TEST_P(Simulator, ServeBouncesOnEachHalf) {
  const SimulationParams p = params_for(GetParam());
  const Trajectory tr = simulate(serve(), p);
  expect_well_formed(tr, p);
  ASSERT_GE(tr.events.size(), 2u);
  const auto& first = tr.events[0];
  const auto& second = tr.events[1];
  EXPECT_EQ(first.type, Type::kBounce);
  EXPECT_EQ(first.side, Side::kRobot);
  EXPECT_LT(first.state.position.y(), 0.0);
  EXPECT_EQ(second.type, Type::kBounce);
  EXPECT_EQ(second.side, Side::kOpponent);
  EXPECT_GT(second.state.position.y(), 0.0);
  EXPECT_TRUE(first.on_table && second.on_table);
  EXPECT_GT(first.time, 0.0);
  EXPECT_LT(first.time, second.time);
  for (const auto* e : {&first, &second}) {
    EXPECT_EQ(e->state.position.z(), 0.0);
    EXPECT_GT(e->state.velocity.z(), 0.0);
  }
  // The first bounce is where the served ball first falls through z = 0.
  const auto t_ref = reference_fall(p, serve(), 0.0, 3.0);
  ASSERT_TRUE(t_ref);
  EXPECT_NEAR(first.time, *t_ref, GetParam() == FlightModelKind::kWorld ? 1e-6 : 1e-9);
  // The post-bounce state is the table contact of the arriving one (with z = 0).
  BallState arriving = fly(p, serve(), first.time);
  arriving.position.z() = 0.0;
  const auto bounced = table_contact(arriving, p.table_contact);
  ASSERT_TRUE(bounced);
  EXPECT_TRUE(CompareMatrices(first.state.position, bounced->position, 1e-6));
  EXPECT_TRUE(CompareMatrices(first.state.velocity, bounced->velocity, 1e-5));
  EXPECT_TRUE(CompareMatrices(first.state.spin, bounced->spin, 1e-3));
  // Later events are later bounces on the opponent's half and finally the floor.
  for (std::size_t i = 2; i < tr.events.size(); ++i) {
    EXPECT_TRUE(tr.events[i].type == Type::kBounce || tr.events[i].type == Type::kFloor);
  }
}

TEST_P(Simulator, LowBallHitsTheNet) {
  const SimulationParams p = params_for(GetParam());
  const Trajectory tr = simulate(into_net(), p);
  expect_well_formed(tr, p);
  ASSERT_EQ(tr.events.size(), 2u);
  EXPECT_EQ(tr.events[0].type, Type::kBounce);
  EXPECT_EQ(tr.events[0].side, Side::kRobot);
  const auto& net = tr.events[1];
  EXPECT_EQ(net.type, Type::kNet);
  EXPECT_FALSE(net.on_table);
  EXPECT_NEAR(net.state.position.y(), 0.0, 1e-6);
  EXPECT_LE(net.state.position.z(), p.table.net_height);
  EXPECT_GE(net.state.position.z(), 0.0);
  EXPECT_LE(std::abs(net.state.position.x()), p.table.net_half_span);
  EXPECT_TRUE(tr.ended_early);
  EXPECT_EQ(tr.end_time, net.time);
  // The arriving state: the flight of the last segment at the net time.
  const auto& last = tr.segments.back();
  const BallState at = fly(p, last.start, net.time - last.start_time);
  EXPECT_TRUE(CompareMatrices(net.state.position, at.position, 1e-6));
  EXPECT_TRUE(CompareMatrices(net.state.velocity, at.velocity, 1e-5));
  // Any time at or after the end gives the final state, in any order.
  const std::vector<double> times{net.time + 1.0, net.time, 10.0, net.time + 1e-3};
  const auto samples = sample(tr, p, times);
  ASSERT_EQ(samples.size(), times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    EXPECT_EQ(samples[i].position, net.state.position) << "t = " << times[i];
    EXPECT_EQ(samples[i].velocity, net.state.velocity) << "t = " << times[i];
  }
}

TEST_P(Simulator, BallOffTheTableFallsToTheFloor) {
  const SimulationParams p = params_for(GetParam());
  const Trajectory tr = simulate(off_side(), p);
  expect_well_formed(tr, p);
  ASSERT_EQ(tr.events.size(), 1u);
  const auto& floor = tr.events[0];
  EXPECT_EQ(floor.type, Type::kFloor);
  EXPECT_FALSE(floor.on_table);
  EXPECT_NEAR(floor.state.position.z(), p.table.floor_z, 1e-6);
  EXPECT_LT(floor.state.velocity.z(), 0.0);
  EXPECT_GT(std::abs(floor.state.position.x()), p.table.half_width());
  EXPECT_TRUE(tr.ended_early);
  EXPECT_EQ(tr.end_time, floor.time);
  const auto t_ref = reference_fall(p, off_side(), p.table.floor_z, 3.0);
  ASSERT_TRUE(t_ref);
  EXPECT_NEAR(floor.time, *t_ref, GetParam() == FlightModelKind::kWorld ? 1e-6 : 1e-9);
  // No bounce even though it passed z = 0 (beyond the table's edge).
  for (const auto& e : tr.events) EXPECT_NE(e.type, Type::kBounce);
}

// A ball dropped from 10 cm bounces in place; its hops are short (0.26 s, then 0.9× each), and
// each must land where its own arc first returns to z = 0.
TEST_P(Simulator, DroppedBallBouncesAtEveryReturnToTheTable) {
  SimulationParams p = params_for(GetParam());
  p.duration = 2.0;
  const BallState drop = ball({0.2, -0.6, 0.1}, {0.0, 0.0, 0.0}, Vec3::Zero());
  const Trajectory tr = simulate(drop, p);
  expect_well_formed(tr, p);
  ASSERT_GE(tr.events.size(), 5u);
  const double tol = GetParam() == FlightModelKind::kWorld ? 1e-6 : 1e-9;
  BallState start = drop;
  double t0 = 0.0;
  int short_hops = 0;
  for (const auto& e : tr.events) {
    ASSERT_EQ(e.type, Type::kBounce);
    const auto t_ref = reference_fall(p, start, 0.0, p.duration - t0);
    ASSERT_TRUE(t_ref);
    EXPECT_NEAR(e.time, t0 + *t_ref, tol) << "bounce after the hop starting at " << t0;
    if (*t_ref < 0.25) ++short_hops;
    // Rebound at e·|v_z|.
    const BallState arriving = fly(p, start, e.time - t0);
    EXPECT_NEAR(e.state.velocity.z(), -p.table_contact.restitution * arriving.velocity.z(), 1e-5);
    start = e.state;
    t0 = e.time;
  }
  EXPECT_GE(short_hops, 5);
}

TEST_P(Simulator, MaxBouncesEndsTheTrajectory) {
  SimulationParams p = params_for(GetParam());
  p.max_bounces = 3;
  const Trajectory tr = simulate(ball({0.2, -0.6, 0.3}, Vec3::Zero(), Vec3::Zero()), p);
  expect_well_formed(tr, p);
  ASSERT_EQ(tr.events.size(), 3u);
  EXPECT_TRUE(tr.ended_early);
  EXPECT_EQ(tr.end_time, tr.events.back().time);
  const auto s = sample(tr, p, {tr.end_time + 0.5});
  EXPECT_EQ(s[0].velocity, tr.events.back().state.velocity);
}

TEST_P(Simulator, SampleFollowsEachSegmentAndTakesThePostBounceState) {
  const SimulationParams p = params_for(GetParam());
  const Trajectory tr = simulate(serve(), p);
  ASSERT_GE(tr.events.size(), 2u);
  std::vector<double> times;
  for (int k = 0; k <= 300; ++k) times.push_back(tr.end_time * k / 300.0);
  for (const auto& e : tr.events) {
    times.push_back(e.time);
    times.push_back(e.time - 1e-7);
  }
  const auto samples = sample(tr, p, times);
  ASSERT_EQ(samples.size(), times.size());
  const double tol = GetParam() == FlightModelKind::kWorld ? 1e-9 : 1e-12;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double t = times[i];
    // The segment holding t: the last one starting at or before it.
    std::size_t seg = 0;
    while (seg + 1 < tr.segments.size() && tr.segments[seg + 1].start_time <= t) ++seg;
    const auto& s = tr.segments[seg];
    if (t >= tr.end_time && tr.ended_early) continue;  // the final state, tested elsewhere
    const BallState want = fly(p, s.start, std::min(t, s.end_time) - s.start_time);
    EXPECT_TRUE(CompareMatrices(samples[i].position, want.position, tol)) << "t = " << t;
    EXPECT_TRUE(CompareMatrices(samples[i].velocity, want.velocity, tol)) << "t = " << t;
  }
  // At a bounce's time: the post-bounce state; just before: still falling onto the table.
  const auto at = sample(tr, p, {tr.events[0].time, tr.events[0].time - 1e-7});
  EXPECT_TRUE(CompareMatrices(at[0].position, tr.events[0].state.position, 1e-12));
  EXPECT_TRUE(CompareMatrices(at[0].velocity, tr.events[0].state.velocity, 1e-12));
  EXPECT_GT(at[0].velocity.z(), 0.0);
  EXPECT_LT(at[1].velocity.z(), 0.0);
  EXPECT_NEAR(at[1].position.z(), 0.0, 1e-5);
  EXPECT_GT(at[1].position.z(), -1e-9);
  // Unsorted times give the same states as sorted ones.
  std::vector<double> shuffled = times;
  std::reverse(shuffled.begin(), shuffled.end());
  std::rotate(shuffled.begin(), shuffled.begin() + 97, shuffled.end());
  const auto again = sample(tr, p, shuffled);
  for (std::size_t i = 0; i < shuffled.size(); ++i) {
    const auto j = static_cast<std::size_t>(
        std::find(times.begin(), times.end(), shuffled[i]) - times.begin());
    EXPECT_TRUE(CompareMatrices(again[i].position, samples[j].position, 1e-12)) << shuffled[i];
    EXPECT_TRUE(CompareMatrices(again[i].velocity, samples[j].velocity, 1e-12)) << shuffled[i];
  }
  // Before 0 is the initial state; after a trajectory that ran its full duration, the state
  // at its end.
  const auto before = sample(tr, p, {-1.0});
  EXPECT_TRUE(CompareMatrices(before[0].position, serve().position, 1e-12));
  SimulationParams short_p = p;
  short_p.duration = 0.05;
  const Trajectory brief = simulate(serve(), short_p);
  EXPECT_FALSE(brief.ended_early);
  EXPECT_EQ(brief.end_time, 0.05);
  const auto late = sample(brief, short_p, {0.05, 1.0});
  const BallState at_end = fly(short_p, serve(), 0.05);
  EXPECT_TRUE(CompareMatrices(late[0].position, at_end.position, 1e-12));
  EXPECT_TRUE(CompareMatrices(late[1].position, at_end.position, 1e-12));
  // An empty request gives an empty answer.
  EXPECT_TRUE(sample(tr, p, {}).empty());
}

TEST(SimulatorModels, BothModelsGiveSimilarEventSequences) {
  alarm(120);
  for (const BallState& b : {serve(), into_net(), off_side()}) {
    const Trajectory a = simulate(b, params_for(FlightModelKind::kPlanner));
    const Trajectory w = simulate(b, params_for(FlightModelKind::kWorld));
    // The same sequence of events; over the first two arcs, similar times and places (they
    // drift apart bounce after bounce: 1–4 cm an arc, more after each table contact).
    ASSERT_EQ(a.events.size(), w.events.size());
    for (std::size_t i = 0; i < a.events.size(); ++i) {
      EXPECT_EQ(a.events[i].type, w.events[i].type) << "event " << i;
    }
    const std::size_t n = std::min<std::size_t>(a.events.size(), 2);
    ASSERT_GE(n, 1u);
    for (std::size_t i = 0; i < n; ++i) {
      SCOPED_TRACE(::testing::Message() << "event " << i << " of the ball from "
                                        << b.position.transpose());
      EXPECT_EQ(a.events[i].type, w.events[i].type);
      EXPECT_EQ(a.events[i].on_table, w.events[i].on_table);
      if (a.events[i].type == Type::kBounce) {
        EXPECT_EQ(a.events[i].side, w.events[i].side);
      }
      EXPECT_NEAR(a.events[i].time, w.events[i].time, 0.02);
      EXPECT_TRUE(CompareMatrices(a.events[i].state.position, w.events[i].state.position, 0.15));
      std::printf("[ info ] %-6s %.4f s vs %.4f s, (%.3f, %.3f) vs (%.3f, %.3f)\n",
                  to_string(a.events[i].type), a.events[i].time, w.events[i].time,
                  a.events[i].state.position.x(), a.events[i].state.position.y(),
                  w.events[i].state.position.x(), w.events[i].state.position.y());
    }
  }
  alarm(0);
}

TEST_P(Simulator, BallPassingBesideTheNetIsNotANetHit) {
  const SimulationParams p = params_for(GetParam());
  // Crosses y = 0 at x = 1.0 m (beyond the net's 0.9125 m half-span), below the net's top.
  const BallState b = ball({1.0, -0.3, 0.1}, {0.0, 3.0, 0.3}, Vec3::Zero());
  const Trajectory tr = simulate(b, p);
  expect_well_formed(tr, p);
  ASSERT_FALSE(tr.events.empty());
  for (const auto& e : tr.events) EXPECT_NE(e.type, Type::kNet);
  EXPECT_EQ(tr.events.back().type, Type::kFloor);
  EXPECT_GT(tr.events.back().state.position.y(), 0.0);
}

TEST(Table, FootprintEdgesCountAndHalves) {
  const TableParams t;
  EXPECT_EQ(t.half_length(), 1.37);
  EXPECT_EQ(t.half_width(), 0.7625);
  EXPECT_EQ(t.net_height, 0.1525);
  EXPECT_EQ(t.net_half_span, 0.9125);
  EXPECT_EQ(t.floor_z, -0.76);
  EXPECT_TRUE(t.on_table(0.7625, 1.37));
  EXPECT_TRUE(t.on_table(-0.7625, -1.37));
  EXPECT_FALSE(t.on_table(std::nextafter(0.7625, 1.0), 0.0));
  EXPECT_FALSE(t.on_table(0.0, std::nextafter(-1.37, -2.0)));
  EXPECT_TRUE(t.on_opponent_half(0.0, 1e-9));
  EXPECT_TRUE(t.on_opponent_half(-0.7625, 1.37));
  EXPECT_FALSE(t.on_opponent_half(0.0, 0.0)) << "the net line is not the opponent's half";
  EXPECT_FALSE(t.on_opponent_half(0.0, -0.5));
  EXPECT_FALSE(t.on_opponent_half(0.8, 0.5));
  EXPECT_EQ(side_of(0.0), Side::kRobot);
  EXPECT_EQ(side_of(-0.3), Side::kRobot);
  EXPECT_EQ(side_of(1e-12), Side::kOpponent);
}

TEST(SimulatorNames, ToString) {
  EXPECT_STREQ(to_string(Type::kBounce), "bounce");
  EXPECT_STREQ(to_string(Type::kNet), "net");
  EXPECT_STREQ(to_string(Type::kFloor), "floor");
  EXPECT_STREQ(to_string(Side::kRobot), "robot");
  EXPECT_STREQ(to_string(Side::kOpponent), "opponent");
}

// Balls that pass over the net: the simulation must end, and it must not fill the trajectory
// with empty segments (restarting the flight at a crossing must make progress). Run in a child
// process under an alarm so that a simulation that never ends fails the test instead of hanging.
int sweep_over_the_net(FlightModelKind model) {
  alarm(10);
  const SimulationParams p = params_for(model);
  int over = 0, bad = 0;
  for (int i = 0; i < 48; ++i) {
    const double vy = 4.0 + 0.5 * (i % 4);
    const double vz = -0.5 - 0.5 * ((i / 4) % 3);
    const double wx = (i / 12) % 2 == 0 ? -30.0 : 20.0;
    const double wz = (i / 24) == 0 ? 0.0 : 15.0;
    const Trajectory tr = simulate(ball({0.1, -1.3, 0.3}, {0.0, vy, vz}, {wx, 0.0, wz}), p);
    bool crossed = false;
    for (const auto& e : tr.events) crossed |= e.state.position.y() > 0.0;
    over += crossed;
    std::size_t empty = 0;
    for (const auto& s : tr.segments) empty += s.end_time <= s.start_time;
    if (empty > 0) {
      std::fprintf(stderr, "ball %d (vy %.1f, vz %.1f, wx %.0f, wz %.0f): %zu of %zu segments are empty\n",
                   i, vy, vz, wx, wz, empty, tr.segments.size());
      ++bad;
    }
  }
  if (over < 24) {
    std::fprintf(stderr, "only %d balls crossed the net\n", over);
    return 2;
  }
  return bad == 0 ? 0 : 1;
}

TEST(SimulatorDeathTest, PassingOverTheNetTerminatesWithoutEmptySegments) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  for (const auto model : {FlightModelKind::kPlanner, FlightModelKind::kWorld}) {
    SCOPED_TRACE(name(model));
    EXPECT_EXIT(std::exit(sweep_over_the_net(model)), ::testing::ExitedWithCode(0), "");
  }
}

}  // namespace
}  // namespace pingpong::physics
