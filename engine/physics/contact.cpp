#include "engine/physics/contact.hpp"

#include <algorithm>

namespace pingpong::physics {

std::optional<BallState> apply_contact(const BallState& ball, const Vec3& n,
                                       const Vec3& surface_velocity, const ContactParams& params) {
  const Vec3 w = ball.velocity - surface_velocity;  // relative velocity
  const double wn = w.dot(n);
  if (!(wn < 0.0)) return std::nullopt;  // not approaching
  const double r = params.ball_radius;
  const double dvn = -(1.0 + params.restitution) * wn;  // > 0
  // Slip of the contact point (at −r·n from the centre) relative to the surface.
  const Vec3 slip = (w - wn * n) + ball.spin.cross(-r * n);
  const double slip_speed = slip.norm();
  Vec3 dvt = Vec3::Zero();
  if (slip_speed > 0.0) {
    double magnitude = params.friction * dvn;
    // A tangential impulse Δvt changes the slip by (5/2)Δvt on a thin shell, so (2/5)|s|
    // brings it exactly to zero: the ball leaves rolling.
    if (params.rolling_cap) magnitude = std::min(magnitude, 0.4 * slip_speed);
    dvt = -magnitude / slip_speed * slip;
  }
  BallState out = ball;
  out.velocity = ball.velocity + dvn * n + dvt;
  out.spin = ball.spin + (3.0 / (2.0 * r)) * (-n).cross(dvt);
  return out;
}

std::optional<BallState> racket_contact(const BallState& ball, const Vec3& racket_velocity,
                                        const ContactParams& params) {
  return apply_contact(ball, Vec3::UnitY(), racket_velocity, params);
}

std::optional<BallState> table_contact(const BallState& ball, const ContactParams& params) {
  return apply_contact(ball, Vec3::UnitZ(), Vec3::Zero(), params);
}

}  // namespace pingpong::physics
