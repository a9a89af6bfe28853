#include "engine/match/opponent.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/LU>

#include "engine/physics/contact.hpp"
#include "engine/physics/plane.hpp"
#include "engine/physics/world_flight.hpp"

namespace pingpong::match {
namespace {

using physics::Plane;
using physics::WorldFlight;

// Where an arc first meets z = 0, flown as physics::simulate flies it (restarting the world
// flight where the ball crosses the net plane), so that simulating a solved state reproduces it.
struct ArcEnd {
  BallState at;       // the arriving state, z set to 0 (what table_contact is applied to)
  Vec2 landing;       // the z = 0 crossing, interpolated within the event tolerance [m]
  double time = 0.0;  // [s] from the arc's start
  bool crossed_net = false;
  double net_z = 0.0;  // the centre's height where it first crossed y = 0 [m]
};

std::optional<ArcEnd> fly_to_table(const physics::WorldFlightParams& world, BallState start,
                                   double max_time) {
  const std::array<Plane, 2> planes{Plane::table(), Plane::net()};
  ArcEnd out;
  double t = 0.0;
  for (int crossings = 0; crossings < 4; ++crossings) {
    const WorldFlight flight(world, start);
    const auto hit = flight.first_event(planes, max_time - t);
    if (!hit) return std::nullopt;
    t += hit->time;
    if (hit->plane == 1) {  // the net plane: note the first crossing, fly on from there
      if (!out.crossed_net) {
        out.crossed_net = true;
        out.net_z = hit->state.position.z();
      }
      start = hit->state;
      continue;
    }
    const BallState& s = hit->state;
    out.at = s;
    out.at.position.z() = 0.0;
    // The crossing state lies at most event_tolerance past z = 0: step back along v to it.
    const double back = s.velocity.z() < 0.0 ? s.position.z() / s.velocity.z() : 0.0;
    out.landing =
        Vec2(s.position.x() - back * s.velocity.x(), s.position.y() - back * s.velocity.y());
    out.time = t;
    return out;
  }
  return std::nullopt;
}

// Damped quasi-Newton on a residual already scaled so that |r_i| ≤ 1 is within tolerance: a
// forward-difference Jacobian, then Broyden's rank-one updates (one flight per iteration instead
// of four), refreshed by finite differences whenever a step fails or stalls. Returns the root,
// or nullopt if it does not converge.
template <typename Residual>
std::optional<Vec3> newton(const Residual& residual, Vec3 v, int max_iterations) {
  constexpr double kGoal = 0.05;    // iterate to 1/20 of the tolerance, then stop
  constexpr double kStep = 1e-4;    // finite-difference step [m/s]
  constexpr double kMaxStep = 5.0;  // largest Newton step [m/s]
  constexpr int kMaxStalls = 3;     // give up after this many fresh-Jacobian steps that barely help
  std::optional<Vec3> r = residual(v);
  if (!r) return std::nullopt;
  Eigen::Matrix3d jac;
  auto difference_jacobian = [&]() -> bool {
    for (int i = 0; i < 3; ++i) {
      Vec3 dv = Vec3::Zero();
      dv[i] = kStep;
      auto ri = residual(v + dv);
      double h = kStep;
      if (!ri) {
        ri = residual(v - dv);
        h = -kStep;
      }
      if (!ri) return false;
      jac.col(i) = (*ri - *r) / h;
    }
    return true;
  };
  if (!difference_jacobian()) return std::nullopt;
  bool fresh = true;  // jac is a finite-difference Jacobian at v
  int stalls = 0;
  for (int it = 0; it < max_iterations; ++it) {
    if (r->cwiseAbs().maxCoeff() <= kGoal) return v;
    Vec3 step = jac.partialPivLu().solve(-*r);
    if (step.allFinite() && step.norm() > kMaxStep) step *= kMaxStep / step.norm();
    const double merit = r->squaredNorm();
    std::optional<Vec3> accepted;
    if (step.allFinite()) {
      double lambda = 1.0;
      for (int halving = 0; halving < (fresh ? 12 : 3); ++halving, lambda *= 0.5) {
        const Vec3 trial = v + lambda * step;
        const auto rt = residual(trial);
        if (rt && rt->squaredNorm() < merit) {
          accepted = rt;
          step *= lambda;
          break;
        }
      }
    }
    // A step that removes less than a tenth of the residual is a stall: with a fresh Jacobian,
    // the iteration is sliding into a local minimum (an aim this arc cannot reach).
    const bool stalled = accepted && accepted->squaredNorm() > 0.81 * merit;
    if (!accepted || stalled) {
      if (!fresh) {  // the Broyden model is stale: refresh it and try again from here
        if (!difference_jacobian()) return std::nullopt;
        fresh = true;
        if (!accepted) continue;
      } else if (!accepted || ++stalls >= kMaxStalls) {
        break;
      }
    } else if (fresh) {
      stalls = 0;
    }
    const Vec3 dr = *accepted - *r;
    v += step;
    r = accepted;
    jac += ((dr - jac * step) * step.transpose()) / step.squaredNorm();
    fresh = false;
  }
  if (r->cwiseAbs().maxCoeff() <= 1.0) return v;
  return std::nullopt;
}

BallState launched(const Vec3& position, const Vec3& velocity, const Vec3& spin) {
  BallState b;
  b.position = position;
  b.velocity = velocity;
  b.spin = spin;
  return b;
}

// The drag-free landing speed of a ball covering `distance` horizontally in time T from height
// h0 down to z = 0: |v|² = (d/T)² + (g·T/2 + h0/T)².
double ballistic_landing_speed(double distance, double h0, double g, double t) {
  const double vh = distance / t;
  const double vz = 0.5 * g * t + h0 / t;
  return std::sqrt(vh * vh + vz * vz);
}

}  // namespace

const char* to_string(SpinKind kind) {
  switch (kind) {
    case SpinKind::kTopspin:
      return "topspin";
    case SpinKind::kBackspin:
      return "backspin";
    case SpinKind::kSidespin:
      return "sidespin";
    case SpinKind::kFlat:
      return "flat";
  }
  return "?";
}

std::optional<SpinKind> spin_kind_from_string(const std::string& name) {
  for (SpinKind k :
       {SpinKind::kTopspin, SpinKind::kBackspin, SpinKind::kSidespin, SpinKind::kFlat}) {
    if (name == to_string(k)) return k;
  }
  return std::nullopt;
}

// The profiles. Typical incoming ball for scale: 6 m/s, 50 rad/s, 0.3 m from the stance, for
// which p ≈ 0.34 (beginner), 0.53 (intermediate), 0.70 (advanced). Speeds are at the bounce on
// the robot's half (a club topspin drive arrives at 8–10 m/s; spin up to ~150 rad/s).
OpponentProfile beginner() {
  OpponentProfile p;
  p.name = "beginner";
  p.reach = 0.5;
  p.reaction = 0.35;
  p.base = 0.85;
  p.speed_coefficient = 0.08;
  p.spin_coefficient = 0.003;
  p.distance_coefficient = 1.0;
  p.placement_error = 0.15;
  p.repertoire = {
      {SpinKind::kFlat, 5.0, 6.5, 0.0, 15.0, 3.0},
      {SpinKind::kTopspin, 5.0, 6.5, 15.0, 40.0, 1.0},
  };
  p.stance = Vec3(0.0, 1.8, 0.25);
  return p;
}

OpponentProfile intermediate() {
  OpponentProfile p;
  p.name = "intermediate";
  p.reach = 0.7;
  p.reaction = 0.25;
  p.base = 0.92;
  p.speed_coefficient = 0.05;
  p.spin_coefficient = 0.0015;
  p.distance_coefficient = 0.6;
  p.placement_error = 0.08;
  p.repertoire = {
      {SpinKind::kFlat, 5.5, 7.5, 0.0, 20.0, 1.0},
      {SpinKind::kTopspin, 6.0, 8.0, 40.0, 90.0, 2.0},
      {SpinKind::kBackspin, 5.0, 6.5, 30.0, 70.0, 1.0},
  };
  p.stance = Vec3(0.0, 1.9, 0.25);
  return p;
}

OpponentProfile advanced() {
  OpponentProfile p;
  p.name = "advanced";
  p.reach = 0.9;
  p.reaction = 0.18;
  p.base = 0.97;
  p.speed_coefficient = 0.03;
  p.spin_coefficient = 0.0008;
  p.distance_coefficient = 0.35;
  p.placement_error = 0.04;
  p.repertoire = {
      {SpinKind::kFlat, 6.5, 8.5, 0.0, 30.0, 1.0},
      {SpinKind::kTopspin, 7.0, 9.0, 80.0, 150.0, 3.0},
      {SpinKind::kBackspin, 5.5, 7.0, 60.0, 120.0, 1.0},
      {SpinKind::kSidespin, 6.0, 8.0, 50.0, 110.0, 1.0},
  };
  p.stance = Vec3(0.0, 2.0, 0.25);
  return p;
}

double return_probability(const OpponentProfile& profile, const BallState& incoming) {
  const double distance = std::abs(incoming.position.x() - profile.stance.x());
  if (distance > profile.reach) return 0.0;
  const double difficulty = profile.speed_coefficient * incoming.velocity.norm() +
                            profile.spin_coefficient * incoming.spin.norm() +
                            profile.distance_coefficient * distance;
  return std::clamp(profile.base * std::exp(-difficulty), 0.0, 1.0);
}

bool decide_return(const OpponentProfile& profile, const BallState& incoming, Rng& rng) {
  const double u = rng.uniform01();
  return u < return_probability(profile, incoming);
}

ShotAim choose_shot(const OpponentProfile& profile, Rng& rng, const physics::TableParams& table,
                    const TargetArea& area) {
  static const ShotType kDefault{SpinKind::kFlat, 5.0, 7.0, 0.0, 20.0, 1.0};
  const ShotType* shot = &kDefault;
  double total = 0.0;
  for (const ShotType& s : profile.repertoire) total += std::max(s.weight, 0.0);
  const double pick = rng.uniform01() * total;
  if (total > 0.0) {
    double acc = 0.0;
    for (const ShotType& s : profile.repertoire) {
      if (!(s.weight > 0.0)) continue;
      shot = &s;
      acc += s.weight;
      if (pick < acc) break;
    }
  }
  ShotAim aim;
  aim.speed = rng.uniform(shot->speed_min, shot->speed_max);
  const double w = rng.uniform(shot->spin_min, shot->spin_max);
  const double side_sign = rng.uniform01() < 0.5 ? -1.0 : 1.0;
  switch (shot->kind) {
    case SpinKind::kTopspin:
    case SpinKind::kFlat:
      aim.spin = Vec3(w, 0.0, 0.0);
      break;
    case SpinKind::kBackspin:
      aim.spin = Vec3(-w, 0.0, 0.0);
      break;
    case SpinKind::kSidespin:
      aim.spin = Vec3(0.0, 0.0, side_sign * w);
      break;
  }
  const double x_max = table.half_width() - area.edge_margin;
  const double y_min = -table.half_length() + area.edge_margin;
  const double x = rng.uniform(-x_max, x_max);
  const double y = rng.uniform(y_min, -area.net_margin);
  const double ex = rng.normal(0.0, profile.placement_error);
  const double ey = rng.normal(0.0, profile.placement_error);
  // The error never carries the aim over the net onto the opponent's own half.
  aim.bounce_point = Vec2(x + ex, std::min(y + ey, -0.01));
  return aim;
}

std::optional<BallState> solve_shot(const physics::WorldFlightParams& world,
                                    const physics::TableParams& table, const Vec3& hit_position,
                                    const ShotAim& aim, const ShotSolveParams& params) {
  if (!(hit_position.y() > 0.0) || !(hit_position.z() > 0.0) || !(aim.bounce_point.y() < 0.0) ||
      !(aim.speed > 0.0) || !hit_position.allFinite() || !aim.spin.allFinite() ||
      !aim.bounce_point.allFinite()) {
    return std::nullopt;
  }
  const Vec2 hit_xy(hit_position.x(), hit_position.y());
  const Vec2 offset = aim.bounce_point - hit_xy;
  const double distance = offset.norm();
  const Vec2 dir = offset / distance;
  const double h0 = hit_position.z();

  auto residual = [&](const Vec3& v) -> std::optional<Vec3> {
    if (!v.allFinite() || v.norm() > params.max_launch_speed) return std::nullopt;
    const auto arc =
        fly_to_table(world, launched(hit_position, v, aim.spin), params.max_flight_time);
    if (!arc) return std::nullopt;
    const Vec2 dp = arc->landing - aim.bounce_point;
    return Vec3(dp.x() / params.position_tolerance, dp.y() / params.position_tolerance,
                (arc->at.velocity.norm() - aim.speed) / params.speed_tolerance);
  };
  auto accept = [&](const Vec3& v) -> bool {
    const auto arc =
        fly_to_table(world, launched(hit_position, v, aim.spin), params.max_flight_time);
    return arc && arc->crossed_net && arc->net_z >= table.net_height + params.net_margin &&
           (arc->landing - aim.bounce_point).cwiseAbs().maxCoeff() <= params.position_tolerance &&
           std::abs(arc->at.velocity.norm() - aim.speed) <= params.speed_tolerance;
  };

  // Drag-free flight times whose landing speed is aim.speed: the low arc (first root) and the
  // high arc (last root); with no root, the time of the slowest landing.
  std::vector<double> times;
  {
    constexpr double kT0 = 0.02, kT1 = 2.5, kDt = 0.005;
    double best_t = kT0, best_f = 1e300;
    double prev_t = kT0;
    double prev_f = ballistic_landing_speed(distance, h0, world.g, kT0) - aim.speed;
    std::vector<double> roots;
    for (double t = kT0 + kDt; t <= kT1; t += kDt) {
      const double f = ballistic_landing_speed(distance, h0, world.g, t) - aim.speed;
      if ((prev_f > 0.0) != (f > 0.0)) roots.push_back(prev_t + kDt * prev_f / (prev_f - f));
      if (f < best_f) {
        best_f = f;
        best_t = t;
      }
      prev_t = t;
      prev_f = f;
    }
    if (roots.empty()) {
      times.push_back(best_t);
    } else {
      times.push_back(roots.front());
      if (params.allow_high_arc && roots.back() > roots.front()) times.push_back(roots.back());
    }
  }
  for (double t : times) {
    const double vh = distance / t;
    const Vec3 guess(vh * dir.x(), vh * dir.y(), (0.5 * world.g * t * t - h0) / t);
    const auto v = newton(residual, guess, params.max_iterations);
    if (v && accept(*v)) return launched(hit_position, *v, aim.spin);
  }
  return std::nullopt;
}

std::optional<BallState> solve_serve(const physics::WorldFlightParams& world,
                                     const physics::TableParams& table, const Vec3& toss_position,
                                     const Vec2& first_bounce, const Vec2& second_bounce,
                                     const Vec3& spin, const ShotSolveParams& params) {
  if (!toss_position.allFinite() || !first_bounce.allFinite() || !second_bounce.allFinite() ||
      !spin.allFinite() || !(toss_position.z() > 0.0)) {
    return std::nullopt;
  }
  const double server_sign = toss_position.y() > 0.0 ? 1.0 : -1.0;
  auto on_server_half = [&](const Vec2& p) {
    return table.on_table(p.x(), p.y()) && server_sign * p.y() > 0.0;
  };
  auto on_receiver_half = [&](const Vec2& p) {
    return table.on_table(p.x(), p.y()) && server_sign * p.y() < 0.0;
  };
  if (!(std::abs(toss_position.y()) > table.half_length()) || !on_server_half(first_bounce) ||
      !on_receiver_half(second_bounce)) {
    return std::nullopt;
  }

  struct Serve {
    ArcEnd first, second;
  };
  auto fly = [&](const Vec3& v) -> std::optional<Serve> {
    if (!v.allFinite() || v.norm() > params.max_launch_speed) return std::nullopt;
    const auto first =
        fly_to_table(world, launched(toss_position, v, spin), params.max_flight_time);
    if (!first) return std::nullopt;
    const auto bounced = physics::table_contact(first->at, params.table_contact);
    if (!bounced) return std::nullopt;
    const auto second = fly_to_table(world, *bounced, params.max_flight_time - first->time);
    if (!second) return std::nullopt;
    return Serve{*first, *second};
  };
  auto residual = [&](const Vec3& v) -> std::optional<Vec3> {
    const auto s = fly(v);
    if (!s) return std::nullopt;
    const Vec2 d2 = s->second.landing - second_bounce;
    return Vec3(d2.x(), d2.y(), s->first.landing.y() - first_bounce.y()) /
           params.position_tolerance;
  };
  auto legal = [&](const Vec3& v) -> bool {
    const auto s = fly(v);
    if (!s) return false;
    return !s->first.crossed_net && on_server_half(s->first.landing) && s->second.crossed_net &&
           s->second.net_z >= table.net_height + params.net_margin &&
           on_receiver_half(s->second.landing) &&
           (s->second.landing - second_bounce).cwiseAbs().maxCoeff() <= params.position_tolerance &&
           std::abs(s->first.landing.y() - first_bounce.y()) <= params.position_tolerance;
  };

  // Drag-free guess along the line towards second_bounce: the first arc takes T1 to the first
  // bounce's depth; the bounce returns e·|v_z| (friction slows the horizontal speed); the second
  // arc is a drag-free parabola z = 0 → 0. Candidate T1: where the second arc's length matches.
  const Vec2 toss_xy(toss_position.x(), toss_position.y());
  const Vec2 line = second_bounce - toss_xy;
  const double total = line.norm();
  const Vec2 dir = line / total;
  const double d1 = (first_bounce.y() - toss_xy.y()) / dir.y();
  const double d2 = total - d1;
  if (!(d1 > 0.0) || !(d2 > 0.0)) return std::nullopt;
  const double z0 = toss_position.z();
  const double g = world.g;
  const double e = params.table_contact.restitution;
  const double mu = params.table_contact.friction;
  auto second_length = [&](double t1) {
    const double vh = d1 / t1;
    const double vz1 = 0.5 * g * t1 + z0 / t1;  // |v_z| arriving at the first bounce
    const double vh_after = vh - std::min(mu * (1.0 + e) * vz1, 0.4 * vh);
    return vh_after * 2.0 * e * vz1 / g;
  };
  std::vector<double> times;
  {
    constexpr double kT0 = 0.03, kT1 = 1.5, kDt = 0.005;
    double prev_t = kT0;
    double prev_f = second_length(kT0) - d2;
    double best_t = kT0, best_f = std::abs(prev_f);
    for (double t = kT0 + kDt; t <= kT1; t += kDt) {
      const double f = second_length(t) - d2;
      if ((prev_f > 0.0) != (f > 0.0)) times.push_back(prev_t + kDt * prev_f / (prev_f - f));
      if (std::abs(f) < best_f) {
        best_f = std::abs(f);
        best_t = t;
      }
      prev_t = t;
      prev_f = f;
    }
    if (times.empty()) times.push_back(best_t);
  }
  for (double t1 : times) {
    const double vh = d1 / t1;
    const Vec3 guess(vh * dir.x(), vh * dir.y(), (0.5 * g * t1 * t1 - z0) / t1);
    const auto v = newton(residual, guess, params.max_iterations);
    if (v && legal(*v)) return launched(toss_position, *v, spin);
  }
  return std::nullopt;
}

}  // namespace pingpong::match
