// Model-error compensation (the paper's future work, §VII; issue 5): predict with the world's
// quadratic-drag model at nominal coefficients what a strike planned on the linear model really
// does, and correct the strike so that the world's landing is on the target.
#pragma once

#include "engine/physics/types.hpp"
#include "engine/physics/world_flight.hpp"
#include "engine/planner/strike.hpp"

namespace pingpong::planner {

// What the world model says a strike does.
struct WorldPrediction {
  bool lands = false;          // the struck ball lands within the flight limit, not in the net
  bool hits_net = false;
  BallState before;            // the ball at T in the world: where the racket must meet it
  BallState after;             // just after the strike
  Vec2 landing = Vec2::Zero();
  Vec3 landing_velocity = Vec3::Zero();
  double flight_time = 0.0;    // [s]
  double error = 0.0;          // landing distance from the target [m]
};

WorldPrediction predict_world(const StrikeModel& model, const BallState& incoming,
                              const StrikeVector& strike, const Vec2& target);
// The same with the incoming ball's world flight given: a caller that tries many strikes on one
// ball (compensate) integrates its path once and reads every meeting from it.
WorldPrediction predict_world(const StrikeModel& model, const physics::WorldFlight& incoming,
                              const StrikeVector& strike, const Vec2& target);

// The rules as the world predicts them for strike `p` (the linear model's verdict on a corrected
// strike is about a ball that does not exist): the meeting point in the workspace, the racket
// within its speed, the landing legal when the problem asks for one. `w` must land.
bool world_rules_ok(const StrikeProblem& problem, const StrikeVector& p, const WorldPrediction& w);

struct Compensation {
  StrikeVector strike = StrikeVector::Zero();
  WorldPrediction world;       // the world's prediction for `strike`
  WorldPrediction uncorrected; // … and for the strike it started from
  int iterations = 0;
  long world_evaluations = 0;
  long linear_evaluations = 0;
};

// Quasi-Newton on the world's landing residual r(p) = landing_world(p) − target, with the linear
// model's Jacobian J (central differences, cheap) in place of the world's: Δ = −J⁺r, min-norm
// over the free components of p, halved until the world's error decreases. Every accepted strike
// satisfies the rules as the world predicts them (meeting point in the workspace, racket within
// its speed, no net, a legal landing when the problem requires one) and, with a racket state,
// the robot's rule 5 at the world's meeting point. One world evaluation costs a few Dormand–Prince
// flights (≈ 10 µs; 50 µs at the 1 ms RK4 it had before issue 17), the Jacobian none.
Compensation compensate(const StrikeProblem& problem, const StrikeVector& start, int iterations);

}  // namespace pingpong::planner
