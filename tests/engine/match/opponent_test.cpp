// Tests of the simulated opponent (issue 5): engine/match/opponent.{hpp,cpp}.
#include "engine/match/opponent.hpp"

#include <cmath>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "engine/physics/simulator.hpp"

namespace pingpong::match {
namespace {

using physics::SimulationParams;
using physics::TrajectoryEvent;

SimulationParams world_sim() {
  SimulationParams sim;
  sim.model = physics::FlightModelKind::kWorld;
  sim.duration = 3.0;
  return sim;
}

BallState ball(Vec3 p, Vec3 v, Vec3 w) {
  BallState b;
  b.position = p;
  b.velocity = v;
  b.spin = w;
  return b;
}

// The solved return, flown by physics::simulate in the world: its first event is a bounce on
// the robot's half at the aim, at the aimed speed, and it cleared the net.
void expect_lands_as_aimed(const BallState& out, const ShotAim& aim) {
  const SimulationParams sim = world_sim();
  const auto traj = physics::simulate(out, sim);
  ASSERT_FALSE(traj.events.empty());
  const TrajectoryEvent& first = traj.events.front();
  ASSERT_EQ(first.type, TrajectoryEvent::Type::kBounce);
  EXPECT_EQ(first.side, physics::Side::kRobot);
  EXPECT_NEAR(first.state.position.x(), aim.bounce_point.x(), 1e-3);
  EXPECT_NEAR(first.state.position.y(), aim.bounce_point.y(), 1e-3);
  // The speed arriving: the state just before the bounce is the end of the first segment.
  ASSERT_GE(traj.segments.size(), 1u);
  const auto before = physics::sample(traj, sim, {first.time - 1e-9}).front();
  EXPECT_NEAR(before.velocity.norm(), aim.speed, 1e-2);
  EXPECT_EQ(out.spin, aim.spin);
}

TEST(SolveShot, BouncesWhereAimedForEachSpin) {
  const physics::WorldFlightParams world;
  const physics::TableParams table;
  const Vec3 hit(0.1, 1.8, 0.25);
  const std::vector<ShotAim> aims = {
      {Vec2(0.0, -0.8), 6.0, Vec3::Zero()},
      {Vec2(-0.5, -1.1), 8.0, Vec3(120.0, 0.0, 0.0)},  // topspin
      {Vec2(0.4, -0.5), 5.5, Vec3(-80.0, 0.0, 0.0)},   // backspin
      {Vec2(0.6, -1.0), 7.0, Vec3(0.0, 0.0, 90.0)},    // sidespin
      {Vec2(-0.6, -1.2), 9.0, Vec3(150.0, 0.0, 0.0)},  // fast, deep, heavy topspin
  };
  for (const ShotAim& aim : aims) {
    SCOPED_TRACE(testing::Message()
                 << "aim " << aim.bounce_point.transpose() << " at " << aim.speed);
    const auto out = solve_shot(world, table, hit, aim);
    ASSERT_TRUE(out.has_value());
    EXPECT_EQ(out->position, hit);
    expect_lands_as_aimed(*out, aim);
  }
}

TEST(SolveShot, TopspinDipsSoItIsLaunchedHigher) {
  // ω = (+w, 0, 0) on a ball moving −y pulls it down: the same bounce at the same speed needs a
  // higher launch (more upward velocity) than a ball without spin.
  const physics::WorldFlightParams world;
  const physics::TableParams table;
  const Vec3 hit(0.0, 1.8, 0.25);
  const auto top = solve_shot(world, table, hit, {Vec2(0.0, -0.9), 7.0, Vec3(100.0, 0, 0)});
  const auto flat = solve_shot(world, table, hit, {Vec2(0.0, -0.9), 7.0, Vec3::Zero()});
  ASSERT_TRUE(top && flat);
  EXPECT_GT(top->velocity.z(), flat->velocity.z() + 0.5);
}

TEST(SolveShot, UnsolvableAimsGiveNullopt) {
  const physics::WorldFlightParams world;
  const physics::TableParams table;
  const Vec3 hit(0.0, 1.8, 0.25);
  // Far too slow to cover 2.6 m.
  EXPECT_FALSE(solve_shot(world, table, hit, {Vec2(0.0, -0.8), 1.0, Vec3::Zero()}));
  // Faster at the bounce than any launch within max_launch_speed could arrive.
  ShotSolveParams p;
  p.max_launch_speed = 12.0;
  EXPECT_FALSE(solve_shot(world, table, hit, {Vec2(0.0, -0.8), 30.0, Vec3::Zero()}, p));
  // On the opponent's own half, or hit from the robot's side.
  EXPECT_FALSE(solve_shot(world, table, hit, {Vec2(0.0, 0.5), 6.0, Vec3::Zero()}));
  EXPECT_FALSE(
      solve_shot(world, table, Vec3(0.0, -0.5, 0.2), {Vec2(0.0, -0.8), 6.0, Vec3::Zero()}));
  // A huge net margin: no arc clears it.
  ShotSolveParams high;
  high.net_margin = 5.0;
  EXPECT_FALSE(solve_shot(world, table, hit, {Vec2(0.0, -0.8), 6.0, Vec3::Zero()}, high));
}

TEST(SolveShot, LowArcIntoTheNetIsRaised) {
  // From low and close to the net, the low arc at this speed cannot clear the net: the solve
  // raises the arc instead of giving up (or reports nullopt; it must never return a net ball).
  const physics::WorldFlightParams world;
  const physics::TableParams table;
  const Vec3 hit(0.0, 0.4, 0.05);
  const ShotAim aim{Vec2(0.0, -0.3), 5.0, Vec3::Zero()};
  const auto out = solve_shot(world, table, hit, aim);
  ASSERT_TRUE(out.has_value());
  expect_lands_as_aimed(*out, aim);
  const auto traj = physics::simulate(*out, world_sim());
  EXPECT_NE(traj.events.front().type, TrajectoryEvent::Type::kNet);

  // From the opponent's usual spot: the low arc clears 2 cm; asking for 30 cm raises the arc.
  const Vec3 back(0.0, 1.8, 0.25);
  const ShotAim deep{Vec2(0.0, -0.8), 6.5, Vec3::Zero()};
  const auto low = solve_shot(world, table, back, deep);
  ShotSolveParams margin;
  margin.net_margin = 0.3;
  const auto raised = solve_shot(world, table, back, deep, margin);
  ASSERT_TRUE(low && raised);
  EXPECT_GT(raised->velocity.z(), low->velocity.z() + 3.0);
  expect_lands_as_aimed(*low, deep);
  expect_lands_as_aimed(*raised, deep);
  // The raised arc really passes y = 0 above h_net + 0.3: sample it where it crosses.
  const auto sim = world_sim();
  const auto tr = physics::simulate(*raised, sim);
  std::vector<double> times;
  for (int i = 0; i <= 3000; ++i) times.push_back(1e-3 * i);
  const auto states = physics::sample(tr, sim, times);
  for (std::size_t i = 1; i < states.size(); ++i) {
    if (states[i - 1].position.y() > 0.0 && states[i].position.y() <= 0.0) {
      EXPECT_GT(states[i].position.z(), table.net_height + 0.3);
    }
  }
  // Without the high branch, the 30 cm margin is unreachable.
  margin.allow_high_arc = false;
  EXPECT_FALSE(solve_shot(world, table, back, deep, margin));
}

TEST(SolveServe, LegalAndWhereAimed) {
  const physics::WorldFlightParams world;
  const physics::TableParams table;
  struct Case {
    Vec3 toss;
    Vec2 first, second;
    Vec3 spin;
  };
  const std::vector<Case> cases = {
      {Vec3(0.2, 1.5, 0.3), Vec2(0.15, 0.8), Vec2(-0.2, -0.9), Vec3::Zero()},
      {Vec3(-0.3, 1.45, 0.25), Vec2(-0.2, 0.9), Vec2(0.4, -0.5),
       Vec3(-60.0, 0.0, 0.0)},  // backspin
      {Vec3(0.0, 1.5, 0.3), Vec2(0.0, 0.6), Vec2(0.0, -1.1), Vec3(50.0, 0.0, 20.0)},
      // The robot serving from its own end.
      {Vec3(0.1, -1.5, 0.3), Vec2(0.1, -0.7), Vec2(-0.3, 0.9), Vec3(0.0, 0.0, 40.0)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::Message() << "serve to " << c.second.transpose());
    const auto out = solve_serve(world, table, c.toss, c.first, c.second, c.spin);
    ASSERT_TRUE(out.has_value());
    EXPECT_EQ(out->spin, c.spin);
    const auto traj = physics::simulate(*out, world_sim());
    ASSERT_GE(traj.events.size(), 2u);
    const auto& b1 = traj.events[0];
    const auto& b2 = traj.events[1];
    const physics::Side server = c.toss.y() > 0 ? physics::Side::kOpponent : physics::Side::kRobot;
    ASSERT_EQ(b1.type, TrajectoryEvent::Type::kBounce);
    ASSERT_EQ(b2.type, TrajectoryEvent::Type::kBounce);
    EXPECT_TRUE(b1.on_table);
    EXPECT_TRUE(b2.on_table);
    EXPECT_EQ(b1.side, server);
    EXPECT_NE(b2.side, server);
    EXPECT_NEAR(b1.state.position.y(), c.first.y(), 1e-3);
    EXPECT_NEAR(b2.state.position.x(), c.second.x(), 1e-3);
    EXPECT_NEAR(b2.state.position.y(), c.second.y(), 1e-3);
  }
}

TEST(SolveServe, IllegalRequestsGiveNullopt) {
  const physics::WorldFlightParams world;
  const physics::TableParams table;
  // Toss in front of the end line; first bounce on the receiver's half; second off the table.
  EXPECT_FALSE(
      solve_serve(world, table, Vec3(0, 1.0, 0.3), Vec2(0, 0.5), Vec2(0, -0.8), Vec3::Zero()));
  EXPECT_FALSE(
      solve_serve(world, table, Vec3(0, 1.5, 0.3), Vec2(0, -0.5), Vec2(0, -0.8), Vec3::Zero()));
  EXPECT_FALSE(
      solve_serve(world, table, Vec3(0, 1.5, 0.3), Vec2(0, 0.5), Vec2(0, -2.0), Vec3::Zero()));
  // A short second bounce from a deep first bounce cannot clear a 1 m net margin.
  ShotSolveParams high;
  high.net_margin = 1.0;
  EXPECT_FALSE(solve_serve(world, table, Vec3(0, 1.5, 0.3), Vec2(0, 1.2), Vec2(0, -0.3),
                           Vec3::Zero(), high));
}

TEST(Opponent, ProfilesAreOrderedOnTheSameBalls) {
  const OpponentProfile profiles[] = {beginner(), intermediate(), advanced()};
  Rng balls(7);
  constexpr int kBalls = 4000;
  int returned[3] = {0, 0, 0};
  for (int i = 0; i < kBalls; ++i) {
    const BallState b = ball(Vec3(balls.uniform(-0.8, 0.8), 1.6, 0.2),
                             Vec3(0.0, balls.uniform(3.0, 12.0), balls.uniform(-2.0, 2.0)),
                             Vec3(balls.uniform(-150.0, 150.0), 0.0, balls.uniform(-50.0, 50.0)));
    const double p[3] = {return_probability(profiles[0], b), return_probability(profiles[1], b),
                         return_probability(profiles[2], b)};
    EXPECT_LE(p[0], p[1]);
    EXPECT_LE(p[1], p[2]);
    // The same uniform for each profile on a ball (common random numbers).
    const Rng draw(1000 + static_cast<std::uint64_t>(i));
    for (int k = 0; k < 3; ++k) {
      Rng r = draw;
      if (decide_return(profiles[k], b, r)) ++returned[k];
    }
  }
  EXPECT_LT(returned[0], returned[1]);
  EXPECT_LT(returned[1], returned[2]);
  // And with independent streams the order holds by a wide margin too.
  int independent[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    Rng b_rng(11), d_rng(100 + static_cast<std::uint64_t>(k));
    for (int i = 0; i < kBalls; ++i) {
      const BallState b =
          ball(Vec3(b_rng.uniform(-0.8, 0.8), 1.6, 0.2), Vec3(0.0, b_rng.uniform(3.0, 12.0), 0.0),
               Vec3(b_rng.uniform(-150.0, 150.0), 0.0, 0.0));
      if (decide_return(profiles[k], b, d_rng)) ++independent[k];
    }
  }
  EXPECT_LT(independent[0] + kBalls / 20, independent[1]);
  EXPECT_LT(independent[1] + kBalls / 20, independent[2]);
}

TEST(Opponent, ReturnProbabilityShape) {
  const OpponentProfile p = intermediate();
  const BallState easy = ball(p.stance, Vec3(0, 2.0, 0), Vec3::Zero());
  BallState fast = easy;
  fast.velocity = Vec3(0, 10.0, 0);
  BallState spun = easy;
  spun.spin = Vec3(150.0, 0, 0);
  BallState wide = easy;
  wide.position.x() += 0.5;
  BallState out_of_reach = easy;
  out_of_reach.position.x() += p.reach + 0.01;
  const double pe = return_probability(p, easy);
  EXPECT_GT(pe, 0.8);
  EXPECT_LE(pe, p.base);
  EXPECT_LT(return_probability(p, fast), pe);
  EXPECT_LT(return_probability(p, spun), pe);
  EXPECT_LT(return_probability(p, wide), pe);
  EXPECT_EQ(return_probability(p, out_of_reach), 0.0);
  EXPECT_NEAR(return_probability(p, fast), p.base * std::exp(-p.speed_coefficient * 10.0), 1e-12);
}

TEST(Opponent, ChooseShotRangesAndSpinAxes) {
  const physics::TableParams table;
  for (const OpponentProfile& p : {beginner(), intermediate(), advanced()}) {
    Rng rng(3);
    for (int i = 0; i < 500; ++i) {
      const ShotAim aim = choose_shot(p, rng, table);
      EXPECT_LT(aim.bounce_point.y(), 0.0);
      bool in_some_type = false;
      for (const ShotType& s : p.repertoire) {
        const double w = aim.spin.norm();
        const bool axis_ok = (s.kind == SpinKind::kTopspin || s.kind == SpinKind::kFlat)
                                 ? aim.spin.x() >= 0.0 && aim.spin.z() == 0.0
                             : s.kind == SpinKind::kBackspin
                                 ? aim.spin.x() <= 0.0 && aim.spin.z() == 0.0
                                 : aim.spin.x() == 0.0;
        if (axis_ok && aim.speed >= s.speed_min && aim.speed <= s.speed_max && w >= s.spin_min &&
            w <= s.spin_max) {
          in_some_type = true;
        }
      }
      EXPECT_TRUE(in_some_type);
    }
  }
  // Advanced places more tightly than intermediate, than beginner: the mean miss of a target
  // area shrunk to one point, the centre of the robot's half.
  auto spread = [&](const OpponentProfile& base_profile) {
    OpponentProfile p = base_profile;
    TargetArea pin;  // a one-point area at the centre of the robot's half
    pin.edge_margin = table.half_width();
    pin.net_margin = table.half_length() - pin.edge_margin;
    Rng rng(5);
    double sum = 0.0;
    for (int i = 0; i < 2000; ++i) {
      const ShotAim aim = choose_shot(p, rng, table, pin);
      sum += std::abs(aim.bounce_point.x());
    }
    return sum / 2000.0;
  };
  EXPECT_LT(spread(advanced()), spread(intermediate()));
  EXPECT_LT(spread(intermediate()), spread(beginner()));
}

TEST(Opponent, ChosenShotsAreMostlySolvableAndLandAsAimed) {
  const physics::WorldFlightParams world;
  const physics::TableParams table;
  for (const OpponentProfile& p : {beginner(), intermediate(), advanced()}) {
    Rng rng(21);
    int solved = 0;
    constexpr int kShots = 12;
    for (int i = 0; i < kShots; ++i) {
      const ShotAim aim = choose_shot(p, rng, table);
      const Vec3 hit(p.stance.x() + rng.uniform(-0.3, 0.3), p.stance.y() - 0.3, p.stance.z());
      const auto out = solve_shot(world, table, hit, aim);
      if (!out) continue;
      ++solved;
      expect_lands_as_aimed(*out, aim);
    }
    EXPECT_GE(solved, kShots - 1) << p.name;
  }
}

TEST(Opponent, DeterministicBySeed) {
  const physics::WorldFlightParams world;
  const physics::TableParams table;
  const OpponentProfile p = advanced();
  auto run = [&](std::uint64_t seed) {
    Rng rng(seed);
    std::vector<double> out;
    for (int i = 0; i < 5; ++i) {
      const ShotAim aim = choose_shot(p, rng, table);
      const BallState in =
          ball(Vec3(rng.uniform(-0.5, 0.5), 1.7, 0.2), Vec3(0, 7, 0), Vec3::Zero());
      out.push_back(decide_return(p, in, rng) ? 1.0 : 0.0);
      const auto s = solve_shot(world, table, Vec3(0.0, 1.7, 0.25), aim);
      out.push_back(aim.bounce_point.x());
      out.push_back(aim.bounce_point.y());
      out.push_back(aim.speed);
      out.push_back(aim.spin.norm());
      if (s) {
        for (int k = 0; k < 3; ++k) out.push_back(s->velocity[k]);
      }
    }
    return out;
  };
  EXPECT_EQ(run(42), run(42));
  EXPECT_NE(run(42), run(43));
}

TEST(Opponent, SpinKindNames) {
  for (SpinKind k :
       {SpinKind::kTopspin, SpinKind::kBackspin, SpinKind::kSidespin, SpinKind::kFlat}) {
    EXPECT_EQ(spin_kind_from_string(to_string(k)), k);
  }
  EXPECT_FALSE(spin_kind_from_string("loop"));
}

}  // namespace
}  // namespace pingpong::match
