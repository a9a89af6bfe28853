// The world's landing of a struck ball (engine/physics/landing.hpp): the first fall through
// z = 0 over the net, on one integration, against the same flight at a 1e-12 tolerance, and the
// net, the robot's own half and the time limit.
#include <array>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "engine/physics/landing.hpp"
#include "engine/physics/plane.hpp"
#include "engine/physics/types.hpp"
#include "engine/physics/world_flight.hpp"
#include "tests/engine/physics/reference.hpp"

namespace pingpong::physics {
namespace {

using pingpong::testing::ball;

// The reference: the same model at a 1e-12 tolerance, the table's fall searched from t = 0 with
// the table's plane alone, and the net plane's crossing before it from its own search.
struct Reference {
  double net_time = 0.0, net_z = 0.0;
  Crossing landing;
};

Reference reference(const BallState& b, double t_end) {
  WorldFlightParams tight;
  tight.tolerance = 1e-12;
  tight.event_tolerance = 1e-12;
  const WorldFlight flight(tight, b);
  Reference r;
  const std::array<Plane, 1> net{Plane{1, 0.0, Plane::kRising}};
  const auto n = flight.first_event(net, t_end);
  EXPECT_TRUE(n.has_value());
  if (n) {
    r.net_time = n->time;
    r.net_z = n->state.position.z();
  }
  const std::array<Plane, 1> table{Plane::table()};
  const auto l = flight.first_event(table, t_end);
  EXPECT_TRUE(l.has_value());
  if (l) r.landing = *l;
  return r;
}

TEST(LandOverNet, StrikesOverTheNetLandWhereATightIntegrationDoes) {
  const TableParams table;
  const WorldFlightParams world;
  // Strikes from the robot's half (drives, a lob, topspin, backspin, sidespin, a slow push).
  const std::vector<BallState> strikes = {
      ball({0.1, -1.4, 0.25}, {0.3, 6.0, 1.5}, {-50.0, 0.0, 20.0}),
      ball({-0.3, -1.6, 0.1}, {1.0, 5.0, 2.0}, {150.0, 150.0, 150.0}),
      ball({0.0, -1.5, 0.2}, {0.4, 4.0, 3.5}, {0.0, 0.0, 0.0}),
      ball({0.2, -1.3, 0.3}, {-0.5, 7.5, 1.4}, {-200.0, 0.0, 0.0}),
      ball({0.0, -1.5, 0.2}, {0.0, 5.0, 1.2}, {120.0, 0.0, 0.0}),
      ball({-0.4, -1.4, 0.25}, {0.8, 5.5, 1.4}, {0.0, 0.0, 180.0}),
      ball({0.1, -0.6, 0.15}, {0.0, 2.5, 1.8}, {0.0, 0.0, 0.0}),
  };
  for (std::size_t i = 0; i < strikes.size(); ++i) {
    const Reference ref = reference(strikes[i], 3.0);
    ASSERT_GT(ref.net_z, table.net_height) << "strike " << i << " must clear the net";
    ASSERT_GT(ref.landing.time, ref.net_time) << "strike " << i;
    const NetLanding l = land_over_net(WorldFlight(world, strikes[i]), table, 3.0);
    EXPECT_FALSE(l.hits_net) << "strike " << i;
    ASSERT_TRUE(l.landing.has_value()) << "strike " << i;
    EXPECT_EQ(l.landing->plane, 0) << "strike " << i;
    EXPECT_NEAR(l.landing->time, ref.landing.time, 1e-7) << "strike " << i;
    EXPECT_LT((l.landing->state.position - ref.landing.state.position).norm(), 1e-6)
        << "strike " << i;
    EXPECT_LT((l.landing->state.velocity - ref.landing.state.velocity).norm(), 1e-5)
        << "strike " << i;
    EXPECT_GT(l.landing->state.position.y(), 0.0) << "strike " << i;
  }
}

TEST(LandOverNet, TheNetStopsABallThatMeetsItsPlaneLowInsideItsSpan) {
  const TableParams table;
  const BallState low = ball({0.0, -0.5, 0.12}, {0.0, 6.0, 0.0}, {0.0, 0.0, 0.0});
  const NetLanding l = land_over_net(WorldFlight(WorldFlightParams{}, low), table, 3.0);
  EXPECT_TRUE(l.hits_net);
  EXPECT_FALSE(l.landing.has_value());
  // The same ball beside the net's post passes the plane and lands beyond it.
  BallState beside = low;
  beside.position.x() = table.net_half_span + 0.1;
  const NetLanding b = land_over_net(WorldFlight(WorldFlightParams{}, beside), table, 3.0);
  EXPECT_FALSE(b.hits_net);
  ASSERT_TRUE(b.landing.has_value());
  EXPECT_GT(b.landing->state.position.y(), 0.0);
}

TEST(LandOverNet, ABallShortOfTheNetLandsOnItsOwnHalfAndALateOneNotAtAll) {
  const TableParams table;
  const BallState short_ball = ball({0.0, -1.2, 0.3}, {0.0, 1.0, 0.5}, {0.0, 0.0, 0.0});
  const NetLanding s = land_over_net(WorldFlight(WorldFlightParams{}, short_ball), table, 3.0);
  EXPECT_FALSE(s.hits_net);
  ASSERT_TRUE(s.landing.has_value());
  EXPECT_LT(s.landing->state.position.y(), 0.0);
  EXPECT_NEAR(s.landing->state.position.z(), 0.0, 1e-6);
  // A limit before the fall: no landing (and no net).
  const BallState drive = ball({0.1, -1.4, 0.25}, {0.3, 6.0, 1.5}, {-50.0, 0.0, 20.0});
  const Reference ref = reference(drive, 3.0);
  const double before_net = 0.5 * ref.net_time;
  const double after_net = 0.5 * (ref.net_time + ref.landing.time);
  for (const double t_end : {before_net, after_net}) {
    const NetLanding late = land_over_net(WorldFlight(WorldFlightParams{}, drive), table, t_end);
    EXPECT_FALSE(late.hits_net) << t_end;
    EXPECT_FALSE(late.landing.has_value()) << t_end;
  }
}

}  // namespace
}  // namespace pingpong::physics
