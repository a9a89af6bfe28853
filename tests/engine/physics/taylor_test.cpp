// The linear flight's Taylor polynomial (issue 17; engine/physics/linear_flight.hpp): inside its
// horizon it agrees with the closed form within the remainder bound it claims (1e-12 m,
// 1e-11 m/s, plus the closed form's own rounding), beyond it the closed form is used unchanged,
// the state is continuous where the two meet, and typical struck balls are inside the horizon
// for their whole flight (or the speed-up would be a claim only).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include <gtest/gtest.h>

#include "engine/physics/linear_flight.hpp"
#include "engine/physics/types.hpp"

namespace pingpong::physics {
namespace {

// A small seeded generator of its own (the test must not depend on the engine's).
struct SplitMix {
  std::uint64_t state;
  double uniform(double lo, double hi) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return lo + (hi - lo) * static_cast<double>(z >> 11) * 0x1.0p-53;
  }
};

BallState random_ball(SplitMix& r, double max_spin) {
  BallState b;
  b.position = Vec3(r.uniform(-0.8, 0.8), r.uniform(-1.5, 1.5), r.uniform(0.0, 0.5));
  b.velocity = Vec3(r.uniform(-2.0, 2.0), r.uniform(-9.0, 9.0), r.uniform(-4.0, 4.0));
  b.spin = Vec3(r.uniform(-max_spin, max_spin), r.uniform(-max_spin, max_spin),
                r.uniform(-max_spin, max_spin));
  return b;
}

TEST(LinearFlightTaylor, WithinItsBoundOfTheClosedFormInsideTheHorizon) {
  SplitMix r{17};
  const LinearFlightParams params;
  int inside = 0;
  double worst_p = 0.0, worst_v = 0.0;
  for (int i = 0; i < 400; ++i) {
    const LinearFlight flight(params, random_ball(r, i < 200 ? 150.0 : 600.0));
    const double horizon = flight.series_horizon();
    ASSERT_GT(horizon, 0.0);
    for (int j = 0; j <= 40; ++j) {
      // Both signs of t (the closed form extrapolates backwards too), up to the horizon.
      const double t = (j % 2 ? -1.0 : 1.0) * std::min(horizon, 3.0) * j / 40.0;
      if (std::abs(t) > horizon) continue;
      Vec3 p, v, pc, vc;
      flight.kinematics_at(t, &p, &v);
      flight.closed_form_kinematics_at(t, &pc, &vc);
      // The closed form's rounding: a few ulps of the largest terms (|x0| + |v0|·|t| + g·t²).
      const double scale = flight.initial().position.norm() +
                           flight.initial().velocity.norm() * (1.0 + std::abs(t)) + 10.0 * t * t;
      const double rounding = 64.0 * std::numeric_limits<double>::epsilon() * scale;
      EXPECT_LE((p - pc).norm(), LinearFlight::kSeriesPositionTolerance + rounding)
          << "flight " << i << " t " << t;
      EXPECT_LE((v - vc).norm(), LinearFlight::kSeriesVelocityTolerance + rounding)
          << "flight " << i << " t " << t;
      worst_p = std::max(worst_p, (p - pc).norm());
      worst_v = std::max(worst_v, (v - vc).norm());
      ++inside;
    }
  }
  EXPECT_GT(inside, 10000);  // the comparison ran where the series is used
  std::printf("series vs closed form over %d states: worst %.3g m, %.3g m/s\n", inside, worst_p,
              worst_v);
}

TEST(LinearFlightTaylor, BeyondTheHorizonItIsTheClosedFormBitForBit) {
  SplitMix r{5};
  const LinearFlightParams params;
  int beyond = 0;
  for (int i = 0; i < 200; ++i) {
    const LinearFlight flight(params, random_ball(r, 2000.0));
    const double horizon = flight.series_horizon();
    for (double t : {horizon * 1.001, horizon * 1.5, horizon + 1.0, -horizon * 1.01}) {
      if (!std::isfinite(t)) continue;
      Vec3 p, v, pc, vc;
      flight.kinematics_at(t, &p, &v);
      flight.closed_form_kinematics_at(t, &pc, &vc);
      EXPECT_EQ(p, pc) << "flight " << i << " t " << t;
      EXPECT_EQ(v, vc) << "flight " << i << " t " << t;
      ++beyond;
    }
  }
  EXPECT_EQ(beyond, 800);
}

TEST(LinearFlightTaylor, ContinuousWhereTheSeriesHandsOverToTheClosedForm) {
  SplitMix r{9};
  const LinearFlightParams params;
  for (int i = 0; i < 200; ++i) {
    const LinearFlight flight(params, random_ball(r, 400.0));
    const double h = flight.series_horizon();
    const double before = std::nextafter(h, 0.0), after = std::nextafter(h, 10.0);
    const BallState a = flight.state_at(before), b = flight.state_at(after);
    EXPECT_LE((a.position - b.position).norm(), 2e-12) << "flight " << i;
    EXPECT_LE((a.velocity - b.velocity).norm(), 2e-11) << "flight " << i;
  }
}

TEST(LinearFlightTaylor, ExactWithoutDragAndSpinOrAcceleration) {
  LinearFlightParams vacuum;
  vacuum.kv = 0.0;
  BallState b;
  b.position = Vec3(0.1, -1.0, 0.3);
  b.velocity = Vec3(0.5, 5.0, 2.0);
  const LinearFlight parabola(vacuum, b);
  EXPECT_EQ(parabola.series_horizon(), std::numeric_limits<double>::infinity());
  for (double t : {0.0, 0.5, 2.0, 30.0}) {
    const Vec3 p = parabola.position_at(t);
    const Vec3 want = b.position + b.velocity * t + Vec3(0.0, 0.0, -0.5 * vacuum.g * t * t);
    EXPECT_LE((p - want).norm(), 1e-13 * (1.0 + t * t)) << t;
  }
  LinearFlightParams weightless;
  weightless.g = 0.0;
  BallState rest;
  rest.position = Vec3(0.0, 0.0, 1.0);
  rest.spin = Vec3(0.0, 100.0, 0.0);
  const LinearFlight still(weightless, rest);
  EXPECT_EQ(still.series_horizon(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(still.position_at(5.0), rest.position);
}

// The speed-up is real only if the planner's flights stay inside the horizon: a struck ball of
// up to 12 m/s is covered for at least a second at up to 100 rad/s of spin and for 0.8 s at up
// to 150 rad/s (a landing is 0.3–1 s away).
TEST(LinearFlightTaylor, TypicalFlightsAreCoveredForTheirLanding) {
  SplitMix r{23};
  const LinearFlightParams params;
  for (const auto& [max_spin, covered] : {std::pair{100.0, 1.0}, std::pair{150.0, 0.8}}) {
    double shortest = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 500; ++i) {
      BallState b = random_ball(r, max_spin);
      b.spin *= std::min(1.0, max_spin / b.spin.norm());
      b.velocity *= std::min(1.0, 12.0 / b.velocity.norm());
      const LinearFlight flight(params, b);
      shortest = std::min(shortest, flight.series_horizon());
    }
    EXPECT_GE(shortest, covered) << "spin up to " << max_spin << " rad/s";
    std::printf("spin up to %g rad/s, speed up to 12 m/s: horizon at least %.3f s\n", max_spin,
                shortest);
  }
}

// A random change of a ball's initial position, velocity and spin (a tangent's direction).
std::array<Vec3, 3> random_change(SplitMix& r) {
  const Vec3 dx0(r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1));
  const Vec3 dv0(r.uniform(-3, 3), r.uniform(-3, 3), r.uniform(-3, 3));
  const Vec3 dw(r.uniform(-50, 50), r.uniform(-50, 50), r.uniform(-50, 50));
  return {dx0, dv0, dw};
}

// A tangent's (dx, dv at t along dx0, dv0, dw) distance from central differences of the closed
// form (step 1e-5: their error is about 1e-10 of the derivative's scale), relative to that scale.
double tangent_error(const LinearFlightParams& params, const BallState& b, double t,
                     const Vec3& dx0, const Vec3& dv0, const Vec3& dw, const Vec3& dx,
                     const Vec3& dv) {
  const double h = 1e-5;
  auto moved = [&](double sign) {
    BallState m = b;
    m.position += sign * h * dx0;
    m.velocity += sign * h * dv0;
    m.spin += sign * h * dw;
    Vec3 p, v;
    LinearFlight(params, m).closed_form_kinematics_at(t, &p, &v);
    return std::pair{p, v};
  };
  const auto [pa, va] = moved(1.0);
  const auto [pb, vb] = moved(-1.0);
  const Vec3 fd_x = (pa - pb) / (2 * h), fd_v = (va - vb) / (2 * h);
  const double scale = 1.0 + fd_x.norm() + fd_v.norm();
  return std::max((dx - fd_x).norm(), (dv - fd_v).norm()) / scale;
}

// `flight`'s tangent at t along `change` checked against tangent_error (below 1e-8), the worst
// error kept in *worst; false when tangent_at refuses.
bool tangent_checked(const LinearFlightParams& params, const BallState& b, double t,
                     const std::array<Vec3, 3>& change, double* worst) {
  Vec3 dx, dv;
  if (!LinearFlight(params, b).tangent_at(t, change[0], change[1], change[2], &dx, &dv)) {
    return false;
  }
  const double error = tangent_error(params, b, t, change[0], change[1], change[2], dx, dv);
  *worst = std::max(*worst, error);
  EXPECT_LT(error, 1e-8) << "t " << t;
  return true;
}

// The flight's tangent (LinearFlight::tangent_at, the sensitivity's derivative since issue 17):
// the derivative of the closed-form solution along a change of the initial position, velocity
// and spin, against central differences of the closed form itself (step 1e-5: their error is
// about 1e-10 of the derivative's scale) wherever the flight's own series is used, and refused
// there only for heavily spun balls.
TEST(LinearFlightTangent, IsTheDerivativeOfTheClosedFormAlongTheChange) {
  SplitMix r{29};
  const LinearFlightParams params;
  double worst = 0.0;
  int checked = 0, refused = 0;
  for (int i = 0; i < 300; ++i) {
    const BallState b = random_ball(r, i < 150 ? 150.0 : 400.0);
    const LinearFlight flight(params, b);
    const std::array<Vec3, 3> change = random_change(r);
    const double horizon = flight.series_horizon();
    for (int j = 1; j <= 10; ++j) {
      const double t = std::min(horizon, 1.5) * j / 10.0;
      if (tangent_checked(params, b, t, change, &worst)) {
        ++checked;
        continue;
      }
      // Refused only for heavy spin (its series would need more than degree 16), never for
      // the planner's typical balls.
      EXPECT_GT(b.spin.norm(), 150.0 * std::sqrt(3.0)) << "ball " << i << " t " << t;
      ++refused;
    }
  }
  EXPECT_EQ(checked + refused, 3000);
  EXPECT_LT(refused, 300);
  std::printf("tangent against central differences: %d checked, worst relative error %.2e; %d "
              "refused\n", checked, worst, refused);
}

// Beyond s = ‖M‖·t = kTangentPieceS the tangent is summed over 2 or 4 legs, each about the
// flight's state at its start: still the derivative of the closed form, for flights of up to 3 s
// (a lob's, with spin up to 400 rad/s a component), where one series of degree 16 refuses most.
TEST(LinearFlightTangent, ALongFlightsTangentIsSummedOverLegs) {
  SplitMix r{37};
  const LinearFlightParams params;
  int checked = 0, legs = 0, refused = 0;
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const BallState b = random_ball(r, i < 100 ? 150.0 : 400.0);
    const std::array<Vec3, 3> change = random_change(r);
    const double t = r.uniform(0.5, 3.0);
    if (!tangent_checked(params, b, t, change, &worst)) {
      // Refused only past four legs' reach: heavy spin (over 150 rad/s a component) flown long.
      EXPECT_GE(i, 100) << "ball " << i << " t " << t;
      ++refused;
      continue;
    }
    ++checked;
    // Summed over legs (one series of degree 16 refuses most of these).
    const double s = std::sqrt(params.kv * params.kv + std::pow(params.km * b.spin.norm(), 2)) * t;
    if (s > LinearFlight::kTangentPieceS) ++legs;
  }
  EXPECT_GE(checked, 150);
  EXPECT_GE(legs, 100);
  EXPECT_LT(refused, 50);
  std::printf("long flights' tangents: %d checked (%d in legs), worst relative error %.2e; %d "
              "refused\n", checked, legs, worst, refused);
}

// Without any acceleration (M v0 + b = 0: a ball falling at its terminal velocity) the flight's
// series is exact but its tangent's is not: the tangent's own bound decides (correct at 0.5 s,
// refused where s = ‖M‖·t passes (n+1)/2).
TEST(LinearFlightTangent, ItsOwnBoundDecidesWhereTheFlightsSeriesIsExact) {
  LinearFlightParams params;
  BallState terminal;
  terminal.velocity = Vec3(0.0, 0.0, -params.g / params.kv);
  const LinearFlight flight(params, terminal);
  Vec3 dx;
  ASSERT_TRUE(flight.tangent_at(0.5, Vec3::Zero(), Vec3(1.0, 0.0, 0.0), Vec3::Zero(), &dx));
  // Along x the drag alone acts: δx(t) = (1 − e^(−Kv t))/Kv, to the tangent's tolerance of its
  // scale (|δv0|·t + t²/2·|δd_2| = 0.59 m here).
  EXPECT_NEAR(dx.x(), (1.0 - std::exp(-params.kv * 0.5)) / params.kv,
              LinearFlight::kTangentTolerance * 0.59);
  EXPECT_NEAR(dx.y(), 0.0, 1e-15);
  EXPECT_FALSE(flight.tangent_at(13.0, Vec3::Zero(), Vec3(1.0, 0.0, 0.0), Vec3::Zero(), &dx));
  // With no drag and no spin (M = 0) the tangent is a finite series too, and exact.
  params.kv = 0.0;
  params.km = 0.0;
  BallState b;
  b.velocity = Vec3(1.0, 2.0, 3.0);
  const LinearFlight vacuum(params, b);
  Vec3 dv;
  ASSERT_TRUE(vacuum.tangent_at(0.5, Vec3(1.0, 0.0, 0.0), Vec3(0.0, 1.0, 0.0), Vec3::Zero(), &dx,
                                &dv));
  EXPECT_NEAR((dx - Vec3(1.0, 0.5, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((dv - Vec3(0.0, 1.0, 0.0)).norm(), 0.0, 1e-15);
}

// The batched tangent (LinearFlight::tangents_at, the landing Jacobian's columns in one sum): each
// column is tangent_at's answer for it alone, bit for bit, whatever the other columns hold (zero
// columns, fewer than kMaxTangents, with and without the velocity), and it is refused exactly
// when tangent_at refuses one of its columns.
TEST(LinearFlightTangent, TheBatchedTangentIsEachColumnsOwnBitForBit) {
  SplitMix r{31};
  const LinearFlightParams params;
  constexpr int C = LinearFlight::kMaxTangents;
  int compared = 0, refused = 0;
  for (int i = 0; i < 200; ++i) {
    const BallState b = random_ball(r, i < 100 ? 150.0 : 400.0);
    const LinearFlight flight(params, b);
    const int count = 1 + i % C;
    LinearFlight::Tangents dx0 = LinearFlight::Tangents::Zero(), dv0 = dx0, dw = dx0;
    for (int j = 0; j < count; ++j) {
      if ((i + j) % 5 == 4) continue;  // a zero column, as a failed contact leaves
      dx0.col(j) = Vec3(r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1));
      dv0.col(j) = Vec3(r.uniform(-3, 3), r.uniform(-3, 3), r.uniform(-3, 3));
      dw.col(j) = Vec3(r.uniform(-50, 50), r.uniform(-50, 50), r.uniform(-50, 50));
    }
    const double t = r.uniform(0.05, 1.2);
    const bool with_v = i % 2 == 0;
    LinearFlight::Tangents dx, dv;
    const bool batched = flight.tangents_at(t, count, dx0, dv0, dw, &dx, with_v ? &dv : nullptr);
    bool alone_all = true;
    for (int j = 0; j < count; ++j) {
      Vec3 x, v;
      const bool alone = flight.tangent_at(t, dx0.col(j), dv0.col(j), dw.col(j), &x,
                                           with_v ? &v : nullptr);
      alone_all = alone_all && alone;
      if (!alone || !batched) continue;
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(dx(k, j), x[k]) << "ball " << i << " column " << j;
        if (with_v) {
          EXPECT_EQ(dv(k, j), v[k]) << "ball " << i << " column " << j;
        }
      }
      ++compared;
    }
    EXPECT_EQ(batched, alone_all) << "ball " << i;
    if (!batched) ++refused;
    // The unused columns answer zero.
    if (batched) {
      for (int j = count; j < C; ++j) EXPECT_EQ(dx.col(j), Vec3::Zero());
    }
  }
  EXPECT_GT(compared, 400);
  EXPECT_LT(refused, 100);
}

}  // namespace
}  // namespace pingpong::physics
