#include "engine/planner/compensation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "engine/physics/contact.hpp"
#include "engine/physics/landing.hpp"
#include "engine/physics/world_flight.hpp"

namespace pingpong::planner {

using physics::WorldFlight;

WorldPrediction predict_world(const StrikeModel& model, const BallState& incoming,
                              const StrikeVector& p, const Vec2& target) {
  return predict_world(model, WorldFlight(model.world, incoming), p, target);
}

WorldPrediction predict_world(const StrikeModel& model, const WorldFlight& incoming,
                              const StrikeVector& p, const Vec2& target) {
  WorldPrediction w;
  w.before = incoming.state_at(std::max(p[0], 0.0));
  const Vec3 normal =
      model.robot.has_wrist ? robot::racket_normal(p[4], p[5]) : Vec3::UnitY();
  const auto struck = physics::apply_contact(w.before, normal, strike_velocity(p), model.racket);
  if (!struck) return w;
  w.after = *struck;
  const WorldFlight out(model.world, w.after);
  const physics::NetLanding l = physics::land_over_net(out, model.table, model.max_flight_time);
  w.hits_net = l.hits_net;
  if (!l.landing) return w;
  w.lands = true;
  w.landing = l.landing->state.position.head<2>();
  w.landing_velocity = l.landing->state.velocity;
  w.flight_time = l.landing->time;
  w.error = (w.landing - target).norm();
  return w;
}

bool world_rules_ok(const StrikeProblem& problem, const StrikeVector& p, const WorldPrediction& w) {
  const StrikeModel& model = problem.model();
  if (!model.robot.workspace.contains(w.before.position)) return false;
  if ((strike_velocity(p).cwiseAbs().array() > model.max_racket_speed).any()) return false;
  return !problem.requires_legal_landing() ||
         model.table.on_opponent_half(w.landing.x(), w.landing.y());
}

namespace {

// N: the searched components of the strike vector (4 or 6); the others stay as they are.
template <int N>
Compensation compensate_n(const StrikeProblem& problem, const StrikeVector& start,
                          int iterations) {
  Compensation c;
  c.strike = start;
  const StrikeModel& model = problem.model();
  // The incoming ball's world path, integrated once (lazily, as far as the latest meeting asked
  // for) and read by every trial strike.
  const WorldFlight incoming(model.world, problem.incoming().initial());
  const Vec2& target = problem.target();
  c.world = predict_world(model, incoming, start, target);
  c.uncorrected = c.world;
  ++c.world_evaluations;
  if (!c.world.lands) return c;
  const StrikeVector lo = problem.lower(), hi = problem.upper();
  auto robot_ok = [&](const StrikeVector& p, const WorldPrediction& w) {
    const auto& rs = problem.robot_start();
    if (!rs) return true;
    return robot::check_strike(model.robot, rs->racket, rs->lead_time, p[0], w.before.position,
                               strike_velocity(p), strike_angles(p))
        .feasible;
  };
  for (int it = 0; it < iterations && c.world.error > 1e-5; ++it) {
    // The linear model's landing Jacobian at the current strike: by the flights' tangents (one
    // evaluation), else by central differences.
    Eigen::Matrix<double, 2, N> J;
    const StrikeOutcome here = problem.linearized(c.strike);
    ++c.linear_evaluations;
    if (here.has_jacobian) J = here.jacobian.template leftCols<N>();
    bool ok = true;
    for (int k = 0; k < N && !here.has_jacobian && ok; ++k) {
      StrikeVector a = c.strike, b = c.strike;
      const double h = 1e-6 * std::max(1.0, hi[k] - lo[k]);
      a[k] = std::min(a[k] + h, hi[k]);
      b[k] = std::max(b[k] - h, lo[k]);
      const StrikeOutcome oa = problem.outcome(a), ob = problem.outcome(b);
      c.linear_evaluations += 2;
      ok = oa.feasible() && ob.feasible() && a[k] > b[k];
      if (ok) J.col(k) = (oa.landing - ob.landing) / (a[k] - b[k]);
    }
    if (!ok) break;
    const Vec2 r = c.world.landing - target;
    Eigen::Matrix<double, N, 1> free = Eigen::Matrix<double, N, 1>::Ones();
    Eigen::Matrix<double, N, 1> delta_n = Eigen::Matrix<double, N, 1>::Zero();
    for (int pass = 0; pass < 3; ++pass) {
      const Eigen::Matrix<double, 2, N> Jf = J * free.asDiagonal();
      const Eigen::Matrix2d JJt = Jf * Jf.transpose();
      if (std::abs(JJt.determinant()) < 1e-18) break;
      delta_n = -Jf.transpose() * JJt.ldlt().solve(r);
      bool clipped = false;
      for (int k = 0; k < N; ++k) {
        const double& delta_k = delta_n[k];
        const double x = c.strike[k] + delta_k;
        if (free[k] > 0.0 && (x < lo[k] || x > hi[k])) {
          free[k] = 0.0;
          clipped = true;
        }
      }
      if (!clipped) break;
    }
    StrikeVector delta = StrikeVector::Zero();
    delta.template head<N>() = delta_n;
    bool improved = false;
    for (double scale = 1.0; scale > 1.0 / 16.0 && !improved; scale *= 0.5) {
      const StrikeVector trial = (c.strike + scale * delta).cwiseMax(lo).cwiseMin(hi);
      const WorldPrediction w = predict_world(model, incoming, trial, target);
      ++c.world_evaluations;
      if (w.lands && w.error < c.world.error && world_rules_ok(problem, trial, w) &&
          robot_ok(trial, w)) {
        c.strike = trial;
        c.world = w;
        improved = true;
      }
    }
    ++c.iterations;
    if (!improved) break;
  }
  return c;
}

}  // namespace

Compensation compensate(const StrikeProblem& problem, const StrikeVector& start, int iterations) {
  return problem.dims() == kWristDims ? compensate_n<kWristDims>(problem, start, iterations)
                                      : compensate_n<kPaperDims>(problem, start, iterations);
}

}  // namespace pingpong::planner
