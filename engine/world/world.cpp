#include "engine/world/world.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/physics/contact.hpp"
#include "engine/physics/landing.hpp"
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
  const double t_lo = std::max(0.0, racket.time - kMeetingWindow);
  const double t_hi = racket.time + kMeetingWindow;
  if (!(t_hi > t_lo)) return out;  // kNoMeeting
  // The face: the plane through the racket's centre with normal n(ψ, θ) (MODEL §8), moving with
  // the racket; its gap is the ball centre's signed distance in front of it. (For the paper's
  // racket, n = ŷ exactly and this is the difference of the y coordinates.)
  const Vec3 n = racket.normal();
  physics::Gap face;
  face.normal = n;
  face.point = racket.position - racket.velocity * racket.time;
  face.velocity = racket.velocity;
  out.racket_angles = racket.angles;
  out.racket_normal = n;

  // The meeting: the first time in the window that the ball, having been in front of the face
  // there, reaches it. The same flight (one integration, its dense output) that
  // planner::predict_world reads, so a meeting at T sees the ball it predicted.
  const std::array<physics::Gap, 1> faces{face};
  const auto meeting = incoming.first_fall(faces, t_lo, t_hi);
  // A fall through z = 0 before it (or, without a meeting, within the window) is a bounce
  // first. A ball starting on the surface and rising counts as above it.
  const std::array<physics::Gap, 1> surface{physics::plane_gap(Plane::table(), ball_at_t0)};
  const auto fell = incoming.first_fall(surface, 0.0, meeting ? meeting->time : t_hi);
  if (fell && (!meeting || fell->time < meeting->time)) {
    out.miss = Miss::kBouncedFirst;
    return out;
  }
  if (!meeting) return out;  // kNoMeeting
  const double t_contact = meeting->time;
  const BallState& at_contact = meeting->state;
  const bool above = ball_at_t0.position.z() > 0.0 || ball_at_t0.velocity.z() > 0.0;
  if (above && at_contact.position.z() <= 0.0) {
    out.miss = Miss::kBouncedFirst;  // it reached the racket at or below the surface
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

  // The landing, as planner::predict_world predicts it (physics/landing.hpp).
  const WorldFlight flight(coefficients.flight, out.after);
  const physics::NetLanding l = physics::land_over_net(flight, table, sim.duration);
  out.hit_net = l.hits_net;
  if (l.landing) {
    out.landed = true;
    out.landing = l.landing->state.position.head<2>();
    out.landing_velocity = l.landing->state.velocity;
    out.flight_time = l.landing->time;
    out.on_opponent_half = table.on_opponent_half(out.landing.x(), out.landing.y());
  }
  return out;
}

}  // namespace pingpong::world
