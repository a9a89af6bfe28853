#include "engine/world/world.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/physics/contact.hpp"
#include "engine/physics/plane.hpp"
#include "engine/physics/world_flight.hpp"

namespace pingpong::world {
namespace {

using physics::Plane;
using physics::WorldFlight;

// nominal · (1 + fraction·n), the factor kept within three standard deviations of 1.
double scaled(double nominal, double fraction, double standard_normal) {
  if (!(fraction > 0.0)) return nominal;
  const double factor =
      std::clamp(1.0 + fraction * standard_normal, 1.0 - 3.0 * fraction, 1.0 + 3.0 * fraction);
  return nominal * factor;
}

double perturb(double value, double stddev, double standard_normal) {
  return stddev == 0.0 ? value : value + stddev * standard_normal;
}

}  // namespace

WorldCoefficients vary(const WorldCoefficients& nominal, Rng& rng, double fraction) {
  std::array<double, 6> n{};
  for (double& x : n) x = rng.normal();
  WorldCoefficients out = nominal;
  out.flight.kd = std::max(0.0, scaled(nominal.flight.kd, fraction, n[0]));
  out.flight.km = scaled(nominal.flight.km, fraction, n[1]);
  out.table.restitution =
      std::clamp(scaled(nominal.table.restitution, fraction, n[2]), 0.0, kMaxRestitution);
  out.table.friction = std::max(0.0, scaled(nominal.table.friction, fraction, n[3]));
  out.racket.restitution =
      std::clamp(scaled(nominal.racket.restitution, fraction, n[4]), 0.0, kMaxRestitution);
  out.racket.friction = std::max(0.0, scaled(nominal.racket.friction, fraction, n[5]));
  return out;
}

BallState observe(const BallState& truth, const SensorNoise& noise, Rng& rng) {
  BallState out = truth;
  for (int i = 0; i < 3; ++i)
    out.position[i] = perturb(truth.position[i], noise.position, rng.normal());
  for (int i = 0; i < 3; ++i)
    out.velocity[i] = perturb(truth.velocity[i], noise.velocity, rng.normal());
  for (int i = 0; i < 3; ++i) out.spin[i] = perturb(truth.spin[i], noise.spin, rng.normal());
  return out;
}

const char* to_string(Miss miss) {
  switch (miss) {
    case Miss::kNone:
      return "none";
    case Miss::kNoMeeting:
      return "no_meeting";
    case Miss::kBouncedFirst:
      return "bounced_first";
    case Miss::kOffRacket:
      return "off_racket";
    case Miss::kNotApproaching:
      return "not_approaching";
  }
  return "?";
}

ExecutedStrike execute_strike(const WorldCoefficients& coefficients, const BallState& ball_at_t0,
                              const robot::Strike& racket, const physics::TableParams& table,
                              double racket_radius, bool with_flight) {
  ExecutedStrike out;
  const WorldFlight incoming(coefficients.flight, ball_at_t0);
  const double h = coefficients.flight.step;
  const double tol = coefficients.flight.event_tolerance;
  const double t_lo = std::max(0.0, racket.time - kMeetingWindow);
  const double t_hi = racket.time + kMeetingWindow;
  if (!(t_hi > t_lo)) return out;  // kNoMeeting
  // The face: the plane through the racket's centre with normal n(ψ, θ) (MODEL §8); the gap is
  // the ball centre's signed distance in front of it. (For the paper's racket, n = ŷ exactly,
  // the products with n's zero components vanish and this is the difference of the y
  // coordinates, bit for bit.)
  const Vec3 n = racket.normal();
  auto gap = [&](double t, const BallState& s) {
    return (s.position - (racket.position + racket.velocity * (t - racket.time))).dot(n);
  };
  out.racket_angles = racket.angles;
  out.racket_normal = n;

  // Step on the same grid as WorldFlight::state_at (whole steps of h from t = 0, then one partial
  // step), so that a meeting at T sees exactly the ball predict_world sees.
  BallState s = ball_at_t0;                                   // the state at grid time k·h
  bool above = s.position.z() > 0.0 || s.velocity.z() > 0.0;  // a fall through z = 0 counts
  bool armed = false;  // the ball has been seen in front of the racket (gap > 0) in the window
  bool found = false;
  double t_contact = 0.0;
  BallState at_contact;
  for (long k = 0;; ++k) {
    const double t_k = static_cast<double>(k) * h;
    if (t_k >= t_hi) break;
    const double t_next = std::min(static_cast<double>(k + 1) * h, t_hi);
    const BallState next = t_next == static_cast<double>(k + 1) * h
                               ? incoming.step(s, h)
                               : incoming.step(s, t_next - t_k);
    if (t_next > t_lo) {
      double a = t_k;
      BallState at_a = s;
      if (t_lo > t_k) {
        a = t_lo;
        at_a = incoming.step(s, t_lo - t_k);
      }
      if (gap(a, at_a) > 0.0) armed = true;
      if (armed && gap(t_next, next) <= 0.0) {
        double lo = a, hi = t_next;
        BallState at_hi = next;
        while (hi - lo > tol) {
          const double mid = 0.5 * (lo + hi);
          const BallState m = incoming.step(s, mid - t_k);
          if (gap(mid, m) > 0.0) {
            lo = mid;
          } else {
            hi = mid;
            at_hi = m;
          }
        }
        found = true;
        t_contact = hi;
        at_contact = at_hi;
        break;
      }
    }
    if (above && next.position.z() <= 0.0) {
      out.miss = Miss::kBouncedFirst;
      return out;
    }
    if (next.position.z() > 0.0) above = true;
    s = next;
  }
  if (!found) return out;  // kNoMeeting

  if (above && at_contact.position.z() <= 0.0) {
    out.miss = Miss::kBouncedFirst;  // it fell through z = 0 in the step it reached the racket
    return out;
  }
  out.contact_time = t_contact;
  out.contact_point = at_contact.position;
  out.racket_centre = racket.position + racket.velocity * (t_contact - racket.time);
  out.before = at_contact;
  const Vec3 d = out.contact_point - out.racket_centre;
  // Within the face's plane, on its horizontal axis u = n × ẑ / |n × ẑ| and w = n × u (for
  // n = ŷ: u = x̂ and w = −ẑ, so the offset is hypot(dx, dz)). |n × ẑ| = cos θ > 0 within the
  // wrist's travel (|θ| < 90°).
  const Vec3 u = n.cross(Vec3::UnitZ()).normalized();
  out.offset = std::hypot(d.dot(u), d.dot(n.cross(u)));
  if (out.offset > racket_radius) {
    out.miss = Miss::kOffRacket;
    return out;
  }
  const auto struck =
      physics::apply_contact(at_contact, n, racket.velocity, coefficients.racket);
  if (!struck) {
    out.miss = Miss::kNotApproaching;
    return out;
  }
  out.hit = true;
  out.miss = Miss::kNone;
  out.after = *struck;

  physics::SimulationParams sim;
  sim.model = physics::FlightModelKind::kWorld;
  sim.world = coefficients.flight;
  sim.table_contact = coefficients.table;
  sim.table = table;
  sim.duration = 3.0;
  if (with_flight) out.flight = physics::simulate(out.after, sim);

  // The landing, as planner::predict_world defines it: the first fall through z = 0, passing (or
  // hitting) the net on the way.
  BallState b = out.after;
  double t = 0.0;
  const std::array<Plane, 2> planes{Plane::table(), Plane{1, 0.0, Plane::kRising}};
  for (int leg = 0; leg < 3; ++leg) {
    const WorldFlight leg_flight(coefficients.flight, b);
    const auto event = leg_flight.first_event(planes, sim.duration - t);
    if (!event) break;
    t += event->time;
    b = event->state;
    if (event->plane == 1) {
      const Vec3& q = b.position;
      if (std::abs(q.x()) <= table.net_half_span && q.z() <= table.net_height && q.z() >= 0.0) {
        out.hit_net = true;
        break;
      }
      continue;
    }
    out.landed = true;
    out.landing = b.position.head<2>();
    out.landing_velocity = b.velocity;
    out.flight_time = t;
    out.on_opponent_half = table.on_opponent_half(out.landing.x(), out.landing.y());
    break;
  }
  return out;
}

}  // namespace pingpong::world
