#include "engine/planner/strike.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/physics/contact.hpp"
#include "engine/robot/wrist_motion.hpp"

namespace pingpong::planner {
namespace {

using physics::LinearFlight;
using physics::Plane;

constexpr double kInfeasibleBase = 1e9;  // per rule rank; feasible costs stay far below
constexpr double kMinQuantity = 1e-6;    // `max` terms divide by at least this

struct QuantityName {
  Quantity q;
  std::string_view name;
};
constexpr std::array<QuantityName, 12> kQuantityNames{{
    {Quantity::kLandingSpeed, "landing_speed"},
    {Quantity::kLandingVy, "landing_vy"},
    {Quantity::kLandingVz, "landing_vz"},
    {Quantity::kSpin, "spin"},
    {Quantity::kSpinX, "spin_x"},
    {Quantity::kSpinY, "spin_y"},
    {Quantity::kSpinZ, "spin_z"},
    {Quantity::kSpinXY, "spin_xy"},
    {Quantity::kMaxHeight, "max_height"},
    {Quantity::kNetClearance, "net_clearance"},
    {Quantity::kFlightTime, "flight_time"},
    {Quantity::kSensitivity, "sensitivity"},
}};

int rank(Infeasibility why) {
  switch (why) {
    case Infeasibility::kNone:
      return 0;
    // One rank, one continuous violation for "does not land legally over the net": hitting the
    // net costs h_net − z at the net, falling short h_net + the shortfall, landing long or wide
    // the distance to the table. So the swarm can walk from a short landing over the net.
    case Infeasibility::kIllegalLanding:
    case Infeasibility::kNet:
      return 1;
    case Infeasibility::kNoLanding:
      return 2;
    case Infeasibility::kRobotLimit:
      return 3;
    case Infeasibility::kNotApproaching:
      return 4;
    case Infeasibility::kRacketTooFast:
      return 5;
    case Infeasibility::kOutOfReach:
      return 6;
  }
  return 7;
}

// The time of the apex (v_z = 0) in (0, t_end), given v_z(0) > 0 > v_z(t_end): a bracketed
// Illinois (regula falsi) solve on the closed-form velocity.
double apex_time(const LinearFlight& flight, double t_end) {
  double a = 0.0, b = t_end;
  Vec3 v;
  flight.kinematics_at(a, nullptr, &v);
  double fa = v.z();
  flight.kinematics_at(b, nullptr, &v);
  double fb = v.z();
  int side = 0;
  double t = a;
  for (int it = 0; it < 60 && b - a > 1e-10; ++it) {
    t = (a * fb - b * fa) / (fb - fa);
    if (!(t > a && t < b)) t = 0.5 * (a + b);
    flight.kinematics_at(t, nullptr, &v);
    const double ft = v.z();
    if (ft == 0.0) return t;
    if ((ft > 0.0) == (fa > 0.0)) {
      a = t;
      fa = ft;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = t;
      fb = ft;
      if (side == +1) fa *= 0.5;
      side = +1;
    }
  }
  return t;
}

}  // namespace

std::string_view to_string(Quantity q) {
  for (const auto& n : kQuantityNames) {
    if (n.q == q) return n.name;
  }
  return "?";
}

bool parse_quantity(std::string_view name, Quantity* out) {
  for (const auto& n : kQuantityNames) {
    if (n.name == name) {
      *out = n.q;
      return true;
    }
  }
  return false;
}

std::string_view to_string(Infeasibility why) {
  switch (why) {
    case Infeasibility::kNone:
      return "feasible";
    case Infeasibility::kOutOfReach:
      return "out_of_reach";
    case Infeasibility::kRacketTooFast:
      return "racket_too_fast";
    case Infeasibility::kNotApproaching:
      return "not_approaching";
    case Infeasibility::kNoLanding:
      return "no_landing";
    case Infeasibility::kRobotLimit:
      return "robot_limit";
    case Infeasibility::kNet:
      return "net";
    case Infeasibility::kIllegalLanding:
      return "illegal_landing";
  }
  return "?";
}

StrikeModel with_robot(StrikeModel model, const robot::RobotModel& robot) {
  model.robot = robot;
  if (robot.has_wrist) {
    model.sensitivity_sigma[4] = robot.wrist.yaw.error;
    model.sensitivity_sigma[5] = robot.wrist.pitch.error;
  }
  return model;
}

StrikeProblem::StrikeProblem(const StrikeModel& model, const BallState& incoming,
                             const Vec2& target, std::span<const Objective> objectives,
                             bool require_legal_landing, InfeasiblePolicy policy,
                             std::optional<RobotStart> robot_start, bool serve)
    : model_(model),
      incoming_(model.flight, incoming),
      target_(target),
      require_legal_landing_(require_legal_landing),
      serve_(serve),
      policy_(policy),
      robot_start_(robot_start) {
  if (objectives.size() > kMaxObjectives) {
    throw std::invalid_argument("objectives: at most 16 terms");
  }
  for (const auto& o : objectives) {
    objectives_[objective_count_++] = o;
    if (o.quantity == Quantity::kMaxHeight) needs_max_height_ = true;
    if (o.quantity == Quantity::kSensitivity) {
      needs_sensitivity_ = true;
      if (!(o.weight >= 0.0)) sensitivity_bounds_ = false;
    }
  }

  // The window for T: the ball's first passage through the workspace, before it meets the table
  // plane again (a second bounce on the robot's half is never struck). Each face of the box is
  // taken as entered and left at most once, which holds for any ball whose horizontal velocity
  // keeps its sign over the window.
  const Workspace& ws = model_.robot.workspace;
  const double horizon = model_.max_flight_time;
  double t_end = horizon;
  if (const auto again = incoming_.first_crossing(Plane::table(), 0.0, horizon)) t_end = *again;
  double t_in = 0.0, t_out = t_end;
  const Vec3 p0 = incoming.position;
  for (int axis = 0; axis < 3; ++axis) {
    // Enter across the lower face (rising) or the upper face (falling) if outside at 0.
    if (p0[axis] < ws.lower[axis]) {
      const auto t = incoming_.first_crossing({axis, ws.lower[axis], Plane::kRising}, 0.0, t_end);
      t_in = std::max(t_in, t ? *t : t_end);
    } else if (p0[axis] > ws.upper[axis]) {
      const auto t = incoming_.first_crossing({axis, ws.upper[axis], Plane::kFalling}, 0.0, t_end);
      t_in = std::max(t_in, t ? *t : t_end);
    }
  }
  // Exits are searched from t = 0: a face the ball leaves before it has entered through
  // another (past the end line while still below the 5 cm floor) closes the window.
  for (int axis = 0; axis < 3; ++axis) {
    const auto lo = incoming_.first_crossing({axis, ws.lower[axis], Plane::kFalling}, 0.0, t_out);
    if (lo) t_out = std::min(t_out, *lo);
    const auto hi = incoming_.first_crossing({axis, ws.upper[axis], Plane::kRising}, 0.0, t_out);
    if (hi) t_out = std::min(t_out, *hi);
  }
  if (t_out <= t_in) t_out = t_in;  // never inside: an empty window
  t_min_ = t_in;
  t_max_ = t_out;
}

StrikeVector StrikeProblem::lower() const {
  const double v = model_.max_racket_speed;
  const robot::RobotModel& r = model_.robot;
  return r.has_wrist ? make_strike(t_min_, -v, -v, -v, -r.wrist.yaw.limit, -r.wrist.pitch.limit)
                     : make_strike(t_min_, -v, -v, -v);
}

StrikeVector StrikeProblem::upper() const {
  const double v = model_.max_racket_speed;
  const robot::RobotModel& r = model_.robot;
  return r.has_wrist ? make_strike(t_max_, v, v, v, r.wrist.yaw.limit, r.wrist.pitch.limit)
                     : make_strike(t_max_, v, v, v);
}

Vec3 StrikeProblem::normal(const StrikeVector& p) const {
  return model_.robot.has_wrist ? robot::racket_normal(p[4], p[5]) : Vec3::UnitY();
}

double StrikeProblem::infeasible_cost(Infeasibility why, double violation) const {
  if (policy_ == InfeasiblePolicy::kInfinity) return std::numeric_limits<double>::infinity();
  return kInfeasibleBase * rank(why) + std::min(violation, 1e8);
}

namespace {

// The first z = 0 crossing of `flight` near `guess` [s]: a perturbation of 1e-6 moves the landing
// time by about as much, so Newton on z from the unperturbed landing converges in a step or two
// (to 1e-12 s; a bracketed search costs about seven evaluations and stops at 1e-10 s). It must
// stay close and descending, else the bracketed search decides.
std::optional<double> landing_time_near(const LinearFlight& flight, double guess, double max_time) {
  double t = guess;
  Vec3 pos, vel;
  for (int i = 0; i < 4 && guess > 0.0; ++i) {
    flight.kinematics_at(t, &pos, &vel);
    if (!(vel.z() < 0.0)) break;
    const double dt = -pos.z() / vel.z();
    t += dt;
    if (!(std::abs(t - guess) <= 1e-3) || !(t > 0.0) || !(t <= max_time)) break;
    if (std::abs(dt) <= 1e-12) return t;
  }
  return flight.first_crossing(physics::Plane::table(), 0.0, max_time);
}

// What fly() found on the way to the landing that counts, for the sensitivity's tangent.
struct LandingPath {
  const LinearFlight* out = nullptr;  // the struck ball's flight
  double t_land = 0.0;                // its landing [s after the strike]
  Vec3 landing_velocity;
  // A serve's bounce on the robot's half and the second flight (null otherwise).
  const LinearFlight* second = nullptr;
  const physics::ContactParams* table_contact = nullptr;
  BallState at_bounce, up;
  double t_second = 0.0;
  Vec3 second_velocity;
};

// The landing's Jacobian in the strike's searched parameters by the tangents: per parameter,
// the contact's change by a forward difference (it has kinks: the rolling cap), then the
// landing's change along it by the struck flight's tangent (δt = −δz/v_z at the landing), all
// parameters in one series sum (LinearFlight::tangents_at). A serve's bounce on the robot's half
// is differenced with each parameter's step and the second flight's tangents summed the same
// way. One contact a parameter and one or two series sums in all, instead of a flight and a
// landing solve a parameter. A parameter whose contact fails on both sides gets a zero column.
// False when a tangent is not available.
bool tangent_jacobian(const StrikeProblem& problem, const StrikeVector& p, const Vec3& normal,
                      const BallState& before, const BallState& struck, const LandingPath& path,
                      LandingJacobian* jacobian) {
  using Tangents = LinearFlight::Tangents;
  static_assert(LinearFlight::kMaxTangents >= kWristDims);
  const bool serve = path.second != nullptr;
  if (!(path.landing_velocity.z() < 0.0)) return false;
  if (serve && !(path.second_velocity.z() < 0.0)) return false;
  const StrikeModel& model = problem.model();
  const int dims = problem.dims();
  jacobian->setZero();
  // `normal` (fly's n(ψ, θ) of p) moves with the face's angles (k = 4, 5) alone: a perturbed
  // angle's normal needs that angle's sine and cosine only, the other's are p's (the same
  // products in the same order as robot::racket_normal, so the same bits).
  double sin_yaw = 0.0, cos_yaw = 1.0, sin_pitch = 0.0, cos_pitch = 1.0;
  if (dims == kWristDims) {
    sin_yaw = std::sin(p[4]);
    cos_yaw = std::cos(p[4]);
    sin_pitch = std::sin(p[5]);
    cos_pitch = std::cos(p[5]);
  }
  auto face = [&](int k, double angle) {
    if (k == 4) return Vec3(std::sin(angle) * cos_pitch, std::cos(angle) * cos_pitch, sin_pitch);
    const double c = std::cos(angle);
    return Vec3(sin_yaw * c, cos_yaw * c, std::sin(angle));
  };
  Tangents dx0 = Tangents::Zero(), dv0 = dx0, dspin = dx0;
  double steps[kWristDims] = {};
  bool column[kWristDims] = {};
  for (int k = 0; k < dims; ++k) {
    const double h = 1e-6 * (k == 0 ? 1.0 : 10.0);
    auto contact = [&](const StrikeVector& q) {
      BallState b = before;
      if (k == 0) problem.incoming().kinematics_at(q[0], &b.position, &b.velocity);
      return physics::apply_contact(b, k >= 4 ? face(k, q[k]) : normal, strike_velocity(q),
                                    model.racket);
    };
    StrikeVector q = p;
    q[k] += h;
    auto moved = contact(q);
    if (!moved) {
      q[k] = p[k] - h;
      if (!(moved = contact(q))) continue;
    }
    const double step = q[k] - p[k];
    dx0.col(k) = (moved->position - struck.position) / step;
    dv0.col(k) = (moved->velocity - struck.velocity) / step;
    dspin.col(k) = (moved->spin - struck.spin) / step;
    steps[k] = step;
    column[k] = true;
  }
  Tangents dx, dv;
  if (!path.out->tangents_at(path.t_land, dims, dx0, dv0, dspin, &dx, serve ? &dv : nullptr)) {
    return false;
  }
  const Vec3& lv = path.landing_velocity;
  if (!serve) {
    for (int k = 0; k < dims; ++k) {
      if (!column[k]) continue;
      const double dt = -dx(2, k) / lv.z();
      jacobian->col(k) = dx.col(k).head<2>() + lv.head<2>() * dt;
    }
    return true;
  }
  // The bounce, per parameter differenced with its own step h.
  const Vec3 landing_acceleration = path.out->acceleration(lv);
  Tangents ux0 = Tangents::Zero(), uv0 = ux0, uspin = ux0;
  for (int k = 0; k < dims; ++k) {
    if (!column[k]) continue;
    const double h = steps[k];
    const double dt = -dx(2, k) / lv.z();
    BallState moved = path.at_bounce;
    moved.position.head<2>() += h * (dx.col(k).head<2>() + lv.head<2>() * dt);
    moved.velocity += h * (dv.col(k) + landing_acceleration * dt);
    moved.spin += h * dspin.col(k);
    const auto up = physics::table_contact(moved, *path.table_contact);
    if (!up) return false;
    const double inv = 1.0 / h;
    ux0.col(k) = (up->position - path.up.position) * inv;
    uv0.col(k) = (up->velocity - path.up.velocity) * inv;
    uspin.col(k) = (up->spin - path.up.spin) * inv;
  }
  Tangents dx2;
  if (!path.second->tangents_at(path.t_second, dims, ux0, uv0, uspin, &dx2)) return false;
  const Vec3& lv2 = path.second_velocity;
  for (int k = 0; k < dims; ++k) {
    if (!column[k]) continue;
    jacobian->col(k) = dx2.col(k).head<2>() + lv2.head<2>() * (-dx2(2, k) / lv2.z());
  }
  return true;
}

// The sensitivity (MODEL §6) from the landing's Jacobian: each column scaled by the parameter's
// actuator σ.
double jacobian_sensitivity(const StrikeProblem& problem, const LandingJacobian& jacobian) {
  double sum = 0.0;
  for (int k = 0; k < problem.dims(); ++k) {
    sum += (jacobian.col(k) * problem.model().sensitivity_sigma[k]).squaredNorm();
  }
  return std::sqrt(sum);
}

}  // namespace

bool StrikeProblem::landing_only(const StrikeVector& p, double t_first, double t_second,
                                 Vec2* landing) const {
  BallState before;
  before.spin = incoming_.initial().spin;
  incoming_.kinematics_at(p[0], &before.position, &before.velocity);
  const auto struck = physics::apply_contact(before, normal(p), strike_velocity(p), model_.racket);
  if (!struck) return false;
  const LinearFlight out(model_.flight, *struck);
  const auto land = landing_time_near(out, t_first, model_.max_flight_time);
  if (!land) return false;
  Vec3 lp, lv;
  out.kinematics_at(*land, &lp, &lv);
  if (serve_) {
    // The landing that counts is the second one, after the bounce on the robot's half.
    BallState at_bounce;
    at_bounce.position = Vec3(lp.x(), lp.y(), 0.0);
    at_bounce.velocity = lv;
    at_bounce.spin = struck->spin;
    const auto up = physics::table_contact(at_bounce, model_.table_contact);
    if (!up) return false;
    const LinearFlight second(model_.flight, *up);
    const auto land2 = landing_time_near(second, t_second, model_.max_flight_time - *land);
    if (!land2) return false;
    lp = second.position_at(*land2);
  }
  *landing = lp.head<2>();
  return true;
}

void StrikeProblem::fly(const StrikeVector& p, bool need_max_height, bool need_sensitivity,
                        StrikeOutcome* o, double cutoff, bool need_jacobian) const {
  const double T = p[0];
  const Vec3 racket = strike_velocity(p);
  auto fail = [o](Infeasibility why, double violation) {
    o->infeasibility = why;
    o->violation = std::max(violation, 0.0);
  };
  o->before.spin = incoming_.initial().spin;
  incoming_.kinematics_at(T, &o->before.position, &o->before.velocity);
  const Workspace& ws = model_.robot.workspace;
  // Rule 1: reach. Also T inside the window, so the ball has not met the table again.
  if (!ws.contains(o->before.position) || T < t_min_ || T > t_max_) {
    const double outside_window = std::max(t_min_ - T, T - t_max_);
    return fail(Infeasibility::kOutOfReach,
                ws.distance(o->before.position) + std::max(outside_window, 0.0));
  }
  // Rule 2: racket speed per component.
  const double over = racket.cwiseAbs().maxCoeff() - model_.max_racket_speed;
  if (over > 0.0) return fail(Infeasibility::kRacketTooFast, over);
  // The wrist's angles within their travel (the search box keeps them there; a warm start or a
  // caller's strike may not).
  const bool wrist = model_.robot.has_wrist;
  if (wrist) {
    o->robot = robot::check_wrist_angles(model_.robot.wrist, strike_angles(p));
    if (!o->robot.feasible) return fail(Infeasibility::kRobotLimit, o->robot.violation + 1e-6);
  }
  o->normal = normal(p);
  // Rule 3: the ball approaches the racket: (v(T) − v_r)·n < 0 (for n = ŷ, v_y(T) − v_yr).
  const double approach =
      wrist ? (o->before.velocity - racket).dot(o->normal) : o->before.velocity.y() - racket.y();
  if (!(approach < 0.0)) return fail(Infeasibility::kNotApproaching, approach + 1e-3);
  // Rule 5: the robot can get there from where it is, in time, and stop inside its travel.
  if (robot_start_) {
    o->robot = robot::check_strike(model_.robot, robot_start_->racket, robot_start_->lead_time, T,
                                   o->before.position, racket, strike_angles(p));
    if (!o->robot.feasible) return fail(Infeasibility::kRobotLimit, o->robot.violation + 1e-6);
  }
  const auto struck = physics::apply_contact(o->before, o->normal, racket, model_.racket);
  if (!struck) return fail(Infeasibility::kNotApproaching, 1e-3);
  o->after = *struck;

  // Rule 4: lands within the limit, without hitting the net.
  const LinearFlight out(model_.flight, o->after);
  const auto land = out.first_crossing(physics::Plane::table(), 0.0, model_.max_flight_time);
  if (!land) {
    const Vec3 end = out.position_at(model_.max_flight_time);
    return fail(Infeasibility::kNoLanding, std::max(end.z(), 0.0) + 1e-3);
  }
  Vec3 lp, lv;
  out.kinematics_at(*land, &lp, &lv);
  const physics::TableParams& table = model_.table;
  // A serve (the ball tossed by the robot): its first landing must be on the robot's half; it
  // bounces there (table contact), and the second flight's landing is the one that counts. Net,
  // legality, apex and the landing quantities are then those of the second flight.
  std::optional<LinearFlight> bounced;
  double first_leg = 0.0;
  double t_final = *land;
  LandingPath path;
  path.out = &out;
  path.t_land = *land;
  path.landing_velocity = lv;
  if (serve_) {
    if (!(table.on_table(lp.x(), lp.y()) && lp.y() < 0.0)) {
      const double dx = std::max(std::abs(lp.x()) - table.half_width(), 0.0);
      const double dy = std::max({lp.y(), -lp.y() - table.half_length(), 0.0});
      return fail(Infeasibility::kIllegalLanding, table.net_height + std::hypot(dx, dy));
    }
    BallState at_bounce;
    at_bounce.position = Vec3(lp.x(), lp.y(), 0.0);
    at_bounce.velocity = lv;
    at_bounce.spin = o->after.spin;
    const auto up = physics::table_contact(at_bounce, model_.table_contact);
    if (!up) return fail(Infeasibility::kNoLanding, 1e-3);
    first_leg = *land;
    bounced.emplace(model_.flight, *up);
    const auto land2 =
        bounced->first_crossing(physics::Plane::table(), 0.0, model_.max_flight_time - first_leg);
    if (!land2) return fail(Infeasibility::kNoLanding, 1e-3);
    t_final = *land2;
    bounced->kinematics_at(t_final, &lp, &lv);
    path.second = &*bounced;
    path.table_contact = &model_.table_contact;
    path.at_bounce = at_bounce;
    path.up = *up;
    path.t_second = t_final;
    path.second_velocity = lv;
  }
  const LinearFlight& flight = bounced ? *bounced : out;
  o->flight_time = first_leg + t_final;
  o->landing = lp.head<2>();
  o->landing_velocity = lv;
  o->crosses_net = false;
  o->net_clearance = 0.0;
  if (flight.initial().position.y() < 0.0 && lp.y() > 0.0) {
    // It crosses y = 0 on its way to the landing.
    if (const auto tn = flight.first_crossing({1, 0.0, Plane::kRising}, 0.0, t_final)) {
      const Vec3 at = flight.position_at(*tn);
      o->crosses_net = true;
      o->net_clearance = at.z() - table.net_height;
      if (std::abs(at.x()) <= table.net_half_span && at.z() <= table.net_height) {
        return fail(Infeasibility::kNet, table.net_height - at.z());
      }
    }
  }
  if ((require_legal_landing_ || serve_) && !table.on_opponent_half(lp.x(), lp.y())) {
    if (lp.y() <= 0.0) {
      // Short of the net: as bad as a net hit at its foot, and worse the shorter it falls.
      return fail(Infeasibility::kIllegalLanding, table.net_height - lp.y());
    }
    const double dx = std::max(std::abs(lp.x()) - table.half_width(), 0.0);
    const double dy = std::max(lp.y() - table.half_length(), 0.0);
    return fail(Infeasibility::kIllegalLanding, std::hypot(dx, dy) + 1e-6);
  }
  o->max_height = flight.initial().position.z();
  if (need_max_height && flight.initial().velocity.z() > 0.0) {
    const double ta = apex_time(flight, t_final);
    o->max_height = std::max(o->max_height, flight.position_at(ta).z());
  }
  o->infeasibility = Infeasibility::kNone;
  o->violation = 0.0;
  o->error = (o->landing - target_).norm();
  if (need_sensitivity && sensitivity_bounds_ && cutoff < std::numeric_limits<double>::infinity()) {
    // The terms in their order without the sensitivity ones: each of those adds ≥ 0, and a sum
    // of the same addends in the same order with more non-negative ones is never smaller (the
    // rounding is monotone), so this bounds the cost below. At or above the cutoff, stop here.
    // The two loops are written alike on purpose: a compiler that contracts a * b + c into an
    // fma (clang's default) contracts both the same way, and an fma is monotone in c too.
    double partial = 0.0;
    for (std::size_t i = 0; i < objective_count_; ++i) {
      const Objective& obj = objectives_[i];
      if (obj.quantity == Quantity::kSensitivity) continue;
      const double q = quantity_value(obj.quantity, *o);
      partial += obj.goal == Goal::kMax ? obj.weight / std::max(q, kMinQuantity) : obj.weight * q;
    }
    if (o->error + partial >= cutoff) {
      o->sensitivity = std::numeric_limits<double>::quiet_NaN();
      o->terms = partial;
      o->cost = o->error + partial;
      return;
    }
  }
  if (need_sensitivity &&
      tangent_jacobian(*this, p, o->normal, o->before, o->after, path, &o->jacobian)) {
    // By the flights' tangents (the landing's Jacobian comes with them).
    o->has_jacobian = true;
    o->sensitivity = jacobian_sensitivity(*this, o->jacobian);
  } else if (need_sensitivity) {
    // Where a tangent is not available (its series would need more than degree 16: extreme
    // spin or a very long flight): forward differences of the landing that counts in each strike
    // parameter, scaled by its actuator σ. The base is recomputed the same way as the perturbed
    // landings (to 1e-12 s), so that the bracketed solve's 1e-10 s does not show in a difference
    // over 1e-6.
    Vec2 base;
    if (!landing_only(p, *land, t_final, &base)) base = o->landing;
    double sum = 0.0;
    for (int k = 0; k < dims(); ++k) {
      StrikeVector q = p;
      const double h = 1e-6 * (k == 0 ? 1.0 : 10.0);
      q[k] += h;
      Vec2 lq;
      if (!landing_only(q, *land, t_final, &lq)) {
        q[k] = p[k] - h;
        if (!landing_only(q, *land, t_final, &lq)) continue;
      }
      const Vec2 column = (lq - base) / (q[k] - p[k]) * model_.sensitivity_sigma[k];
      sum += column.squaredNorm();
    }
    o->sensitivity = std::sqrt(sum);
  }
  double terms = 0.0;
  for (std::size_t i = 0; i < objective_count_; ++i) {
    const Objective& obj = objectives_[i];
    const double q = quantity_value(obj.quantity, *o);
    terms += obj.goal == Goal::kMax ? obj.weight / std::max(q, kMinQuantity) : obj.weight * q;
  }
  o->terms = terms;
  o->cost = o->error + terms;
  if (need_jacobian && !need_sensitivity && o->cost < cutoff) {
    o->has_jacobian =
        tangent_jacobian(*this, p, o->normal, o->before, o->after, path, &o->jacobian);
  }
}

double quantity_value(Quantity q, const StrikeOutcome& o) {
  const Vec3& w = o.after.spin;
  switch (q) {
    case Quantity::kLandingSpeed:
      return o.landing_velocity.norm();
    case Quantity::kLandingVy:
      return std::abs(o.landing_velocity.y());
    case Quantity::kLandingVz:
      return std::abs(o.landing_velocity.z());
    case Quantity::kSpin:
      return w.norm();
    case Quantity::kSpinX:
      return std::abs(w.x());
    case Quantity::kSpinY:
      return std::abs(w.y());
    case Quantity::kSpinZ:
      return std::abs(w.z());
    case Quantity::kSpinXY:
      return std::hypot(w.x(), w.y());
    case Quantity::kMaxHeight:
      return o.max_height;
    case Quantity::kNetClearance:
      return o.net_clearance;
    case Quantity::kFlightTime:
      return o.flight_time;
    case Quantity::kSensitivity:
      return o.sensitivity;
  }
  return 0.0;
}

double StrikeProblem::cost(const StrikeVector& p) const {
  StrikeOutcome o;
  fly(p, needs_max_height_, needs_sensitivity_, &o);
  if (!o.feasible()) return infeasible_cost(o.infeasibility, o.violation);
  return o.cost;
}

double StrikeProblem::cost(const StrikeVector& p, double cutoff) const {
  StrikeOutcome o;
  fly(p, needs_max_height_, needs_sensitivity_, &o, cutoff);
  if (!o.feasible()) return infeasible_cost(o.infeasibility, o.violation);
  return o.cost;
}

StrikeOutcome StrikeProblem::outcome(const StrikeVector& p, double cutoff) const {
  StrikeOutcome o;
  fly(p, needs_max_height_, needs_sensitivity_, &o, cutoff);
  if (!o.feasible()) o.cost = infeasible_cost(o.infeasibility, o.violation);
  return o;
}

StrikeOutcome StrikeProblem::linearized(const StrikeVector& p, double cutoff) const {
  StrikeOutcome o;
  fly(p, needs_max_height_, needs_sensitivity_, &o, cutoff, true);
  if (!o.feasible()) o.cost = infeasible_cost(o.infeasibility, o.violation);
  return o;
}

StrikeOutcome StrikeProblem::evaluate(const StrikeVector& p) const {
  StrikeOutcome o;
  fly(p, true, needs_sensitivity_, &o);
  if (!o.feasible()) o.cost = infeasible_cost(o.infeasibility, o.violation);
  return o;
}

StrikeOutcome StrikeProblem::outcome(const StrikeVector& p) const {
  StrikeOutcome o;
  fly(p, needs_max_height_, needs_sensitivity_, &o);
  if (!o.feasible()) o.cost = infeasible_cost(o.infeasibility, o.violation);
  return o;
}

}  // namespace pingpong::planner
