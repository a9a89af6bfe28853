// The robot's motion (issue 4; paper §II steps E–F; MODEL §6 rule 5): from the racket's state
// now to the strike state exactly at the strike time, a follow-through braking to rest inside the
// workspace, then back to the ready pose.
//
// The profile. The axes of a Cartesian robot are independent, so each axis is a double
// integrator with |v| ≤ v_max, |a| ≤ a_max and its travel [lower, upper], and the approach is a
// two-point boundary value problem with a FIXED final time: (p0, v0) at 0 to (p1, v1) at exactly
// D = lead_time + T. Time-optimal profiles do not fit: they arrive early and would have to wait,
// which a racket that must be moving at v1 ≠ 0 at the strike cannot do. Polynomials (cubic,
// quintic) do fit, but their extrema must be found by root finding, and they need more peak
// acceleration than a bang–bang for the same boundary states, so they refuse strikes the robot
// could make. So every approach here is piecewise-constant acceleration, at most three phases:
// accelerate at +A or −A, coast, accelerate at ±A, solved in closed form:
//
//  * the LEAST-ACCELERATION profile (the default): the smallest A for which a bang–coast–bang
//    meets the boundary states, i.e. the least peak acceleration of ANY motion that does
//    (for a double integrator with fixed final time the extreme displacements reachable under
//    |a| ≤ A are the two bang–bang profiles, nested in A, so the least A puts Δ on one of them):
//    with E = Δ − (v0 + v1)·D/2 and δ = v1 − v0, A = (2|E| + √(4E² + D²δ²)) / D² and one switch;
//    if its peak speed would exceed v_max, it coasts at ±v_max and
//    A = ((v_max ∓ v0)² + (v_max ∓ v1)²) / (2·(v_max·D ∓ Δ)). Gentle: for typical strikes
//    A is a few m/s², which a real servo tracks far better than a_max.
//  * the FULL-ACCELERATION profile (when the gentle one would leave the workspace, e.g. a strike
//    velocity pointing away from the displacement, whose turn-around overshoot is v1²/(2A)):
//    A = a_max with the coast velocity solved (one square root). Each of its turn-arounds brakes at
//    a_max, the shortest overshoot any motion within the limits can make, so if it leaves the
//    workspace every motion does.
//
// Hence the check is exact, not conservative: a strike is refused only when no motion within
// the limits exists. The limits hold along the whole motion by construction: |a| ≤ a_max since
// the acceleration is piecewise constant with |a| = A ≤ a_max or 0; the velocity is piecewise
// linear, so its extrema are at phase boundaries (v0, the coast or peak velocity, v1), each
// checked; the position is piecewise quadratic, its extrema at phase ends or where v crosses 0
// (p − v²/(2a)), each checked. The follow-through brakes each moving axis at a_max from v1
// (monotone, the shortest stop: p1 + v1|v1|/(2 a_max)); the return is the time-optimal rest-to-rest
// profile at the limits (triangle or trapezoid, monotone between two points of the box). The
// acceleration jumps at phase boundaries (no jerk limit).
//
// A refused strike names the first axis (x, then y, then z) that fails and the first check it
// fails, in this order: the racket now, the ready pose and the strike point inside the travel
// (workspace); |v0|, |v1| ≤ v_max (velocity); the approach (acceleration, then velocity); its
// turn-arounds inside the travel (workspace); the follow-through's stop inside it (workspace).
// The time limit (no axis) comes before all of them. Violations, each ≥ 0:
//   workspace     metres outside the travel (of the point, the turn-around or the stop);
//   velocity      m/s over v_max: of |v0| or |v1|, or of the least peak speed at which a motion
//                 within a_max covers the distance (when the speed limit is what makes it fail);
//   acceleration  m/s² over a_max of the least peak acceleration, even at unlimited speed;
//   time          seconds the strike lies in the past: D ≤ 0.
#pragma once

#include <array>
#include <string_view>
#include <vector>

#include "engine/robot/robot.hpp"

namespace pingpong::robot {

enum class Limit { kNone, kVelocity, kAcceleration, kWorkspace, kTime };
std::string_view to_string(Limit limit);  // "none", "velocity", "acceleration", "workspace", "time"

// A verdict on a motion: feasible, or the first axis and limit that make it impossible.
inline constexpr int kYawAxis = 3;    // Feasibility::axis of the wrist's yaw ψ
inline constexpr int kPitchAxis = 4;  // … and of its pitch θ
std::string_view axis_name(int axis);  // "x", "y", "z", "yaw", "pitch" ("" for −1)

struct Feasibility {
  bool feasible = true;
  int axis = -1;               // 0, 1, 2 for x, y, z; 3, 4 for yaw, pitch; −1 none or time
  Limit limit = Limit::kNone;
  double violation = 0.0;      // how far past the limit, in the limit's unit (≥ 0; see above)
};
// A refusal naming `axis` and `limit`; the violation is clamped at 0 from below (NaN is kept).
Feasibility refused(int axis, Limit limit, double violation);

// One axis's travel and limits.
struct AxisLimits {
  double lower = 0.0, upper = 0.0;  // travel [m]
  double max_velocity = 0.0;        // [m/s]
  double max_acceleration = 0.0;    // [m/s²]
};
AxisLimits axis_limits(const RobotModel& model, int axis);

// A phase of constant acceleration.
struct Phase {
  double duration = 0.0;      // [s] (≥ 0)
  double acceleration = 0.0;  // [m/s²]
};

enum class Profile { kLeastAcceleration, kFullAcceleration };

// The time-optimal rest-to-rest move over `distance` (signed): a triangle, or a trapezoid at
// v_max; its phases' durations add up to the move's time.
std::array<Phase, 3> rest_to_rest(double distance, double v_max, double a_max);

// One axis's approach, from (p0, v0) at 0 to (p1, v1) at `duration`.
struct AxisApproach {
  Feasibility feasibility;     // its `axis` is −1: the caller knows which axis it asked about
  Profile profile = Profile::kLeastAcceleration;
  std::array<Phase, 3> phases{};  // accelerate, coast (acceleration 0), accelerate
  double acceleration = 0.0;      // the profile's A: its peak |a| [m/s²]
  double least_acceleration = 0.0;  // the least peak |a| of any motion meeting the boundary states
};
// The approach alone (boundary speeds, acceleration, speed, workspace excursions); allocates
// nothing. The end points themselves are not checked against the travel here.
AxisApproach solve_axis_approach(const AxisLimits& limits, double p0, double v0, double p1,
                                 double v1, double duration);

// MODEL §6 rule 5 (and §8 for the wrist): can the robot, in the state `now` at time 0, strike at
// `lead_time + T` at `strike_position` with `strike_velocity` and the face at `strike_angles`,
// then stop inside its workspace (and return to the ready pose)? Closed form, a few square roots
// per axis, no allocation: for the PSO's inner loop. The wrist's axes (checked after the linear
// ones, yaw then pitch) must reach their strike angles from `now.angles` (at rest) by
// `settle_time` before the strike (engine/robot/wrist_motion.hpp); the angles are ignored for a
// robot without a wrist.
Feasibility check_strike(const RobotModel& model, const RacketState& now, double lead_time,
                         double T, const Vec3& strike_position, const Vec3& strike_velocity,
                         const Vec2& strike_angles = Vec2::Zero());

// A piece of one axis's motion: constant acceleration from `start` until the next segment's start.
struct Segment {
  double start = 0.0;         // [s from now]
  double position = 0.0;      // at `start` [m]
  double velocity = 0.0;      // at `start` [m/s]
  double acceleration = 0.0;  // [m/s²]
  // The state `dt` after `start` (the segment's own polynomial, also past its end).
  double position_after(double dt) const {
    return position + dt * (velocity + 0.5 * acceleration * dt);
  }
  double velocity_after(double dt) const { return velocity + acceleration * dt; }
};

inline constexpr int kMaxSegments = 9;  // approach 3, follow-through 1, rest 1, return 3, ready 1

// One axis over the whole motion. The last segment is the rest at the ready pose, for ever.
struct AxisMotion {
  std::array<Segment, kMaxSegments> segments{};
  int count = 0;
  // The segment in force at `t`: the last one with start ≤ t (the first one for t < 0).
  const Segment& at(double t) const;
  // The end of segment `i` (the next one's start; +∞ for the last).
  double end(int i) const;
  // Appends a segment (at most kMaxSegments in all).
  void push(double start, double position, double velocity, double acceleration);
};

// The whole motion, from now (t = 0, the racket's given state) to the ready pose.
struct Motion {
  std::array<AxisMotion, 3> axes;
  // The wrist's yaw and pitch (angles [rad], rates [rad/s], accelerations [rad/s²] in the
  // segments' position, velocity and acceleration), when the robot has one.
  bool has_wrist = false;
  std::array<AxisMotion, 2> rotary;
  std::array<Profile, 3> profiles{};  // each axis's approach profile
  Vec3 approach_acceleration = Vec3::Zero();  // each axis's approach A [m/s²]
  double strike_time = 0.0;  // lead_time + T: the strike [s from now]
  double stop_time = 0.0;    // every axis at rest after the follow-through [s from now]
  double ready_time = 0.0;   // every axis at rest at the ready pose [s from now]
  Vec3 stop_position = Vec3::Zero();  // where the follow-through ends [m]

  // The state at `t`, right-continuous: at a phase boundary the acceleration is the new phase's,
  // and at `strike_time` the state is exactly the strike state. Null outputs are skipped.
  void state_at(double t, Vec3* position, Vec3* velocity, Vec3* acceleration) const;
  // The wrist's angles (ψ, θ) and rates at `t` (zero without a wrist). Null outputs are skipped.
  void angles_at(double t, Vec2* angles, Vec2* rates) const;
};

struct MotionPlan {
  Feasibility feasibility;  // the same verdict as check_strike's for the same arguments
  Motion motion;            // meaningful only when feasible
};
MotionPlan plan_motion(const RobotModel& model, const RacketState& now, double lead_time,
                       double T, const Vec3& strike_position, const Vec3& strike_velocity,
                       const Vec2& strike_angles = Vec2::Zero());

// An independent analytic check of a built motion against the model's limits: |a| on every
// segment, |v| at every segment boundary (its extrema: the velocity is piecewise linear), the
// position at every boundary and wherever the velocity crosses zero (its extrema), and the last
// segment at rest. `tolerance` is relative to each limit (velocity, acceleration) or absolute [m].
Feasibility check_motion(const RobotModel& model, const Motion& motion, double tolerance = 1e-9);

inline constexpr double kMaxSampleStep = 0.005;  // [s]

// The motion sampled at most `max_step` apart, from 0 through a sample exactly at `strike_time`
// to `stop_time` (at rest), or on to `ready_time` when `through_return`. Each stretch (approach,
// follow-through, return) is split into equal steps, so its end points are samples.
struct MotionSamples {
  std::vector<double> times;  // [s from now]
  std::vector<Vec3> position, velocity, acceleration;
  std::vector<Vec2> angles, angular_velocity;  // the wrist's (ψ, θ) [rad], [rad/s]; 0 without
};
MotionSamples sample_motion(const Motion& motion, double max_step = kMaxSampleStep,
                            bool through_return = false);

}  // namespace pingpong::robot
