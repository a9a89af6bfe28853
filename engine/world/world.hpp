// The world a simulated match is played in (issue 5, MODEL §3–5): the true flight and contact
// coefficients (varied per match around nominal; the robot never reads them), noisy sensing of
// the ball, and the execution of a strike, where the ball meets the racket that the robot
// actually swings rather than the one it planned.
#pragma once

#include <Eigen/Core>

#include "engine/physics/simulator.hpp"
#include "engine/physics/types.hpp"
#include "engine/core/random.hpp"
#include "engine/robot/robot.hpp"

namespace pingpong::world {

using physics::BallState;
using physics::Vec3;
using Vec2 = Eigen::Vector2d;

// The world's true coefficients: quadratic-drag flight (kd, km), table and racket contact.
struct WorldCoefficients {
  physics::WorldFlightParams flight;
  physics::ContactParams table = physics::kTableContact;
  physics::ContactParams racket = physics::kRacketContact;
};

// Largest restitution `vary` produces [-]: a ball never leaves a surface faster than it came.
inline constexpr double kMaxRestitution = 0.98;

// The nominal coefficients with kd, km, table e, table μ, racket e, racket μ (drawn in that
// order, always six standard normals) each multiplied by (1 + fraction·N(0,1)); the factor is
// clamped to [1 − 3·fraction, 1 + 3·fraction], restitutions to [0, kMaxRestitution] and
// frictions to ≥ 0. `fraction` ≤ 0 returns the nominal coefficients (the draws still happen).
// Everything else (g, the integrator and its tolerance, event tolerance, ball radius, rolling cap) is nominal.
WorldCoefficients vary(const WorldCoefficients& nominal, Rng& rng, double fraction);

// Sensor noise: standard deviations per component (0: a perfect sensor).
struct SensorNoise {
  double position = 0.0;  // [m]
  double velocity = 0.0;  // [m/s]
  double spin = 0.0;      // [rad/s]
};

// What the robot's sensors report for the true state `truth`: each component plus an independent
// zero-mean normal error. Always draws nine standard normals, in the order position x, y, z,
// velocity x, y, z, spin x, y, z (also for zero deviations, so the draws that follow do not
// depend on the noise); a zero deviation leaves its components exactly as they are.
BallState observe(const BallState& truth, const SensorNoise& noise, Rng& rng);

// Why a strike did not hit the ball.
enum class Miss {
  kNone,           // it hit
  kNoMeeting,      // the ball's centre never reached the racket's plane within the search window
  kBouncedFirst,   // the ball fell back onto the table plane (z = 0) before reaching the racket
  kOffRacket,      // it reached the racket's plane farther than the racket's radius from its centre
  kNotApproaching  // at the meeting the ball does not approach the racket ((v − u)·ŷ ≥ 0)
};
const char* to_string(Miss miss);

struct ExecutedStrike {
  bool hit = false;  // false: a miss (see `miss`)
  Miss miss = Miss::kNoMeeting;
  // Where and when the ball's centre met the racket's plane: set for a hit and for kOffRacket
  // (so the caller sees by how much it missed) and kNotApproaching; zero otherwise.
  double contact_time = 0.0;          // [s] after t = 0
  Vec3 contact_point = Vec3::Zero();  // the ball's centre then [m]
  Vec3 racket_centre = Vec3::Zero();  // the racket's centre then [m]
  double offset = 0.0;  // |contact point − racket centre| within the racket's face plane [m]
  Vec2 racket_angles = Vec2::Zero();     // the face's (ψ, θ) as executed [rad]
  Vec3 racket_normal = Vec3::UnitY();    // n(ψ, θ) as executed
  BallState before;     // the ball at the meeting, just before the contact
  BallState after;      // just after the contact (hit only)
  // The struck ball's flight in the world, through table bounces, net and floor, for 3 s from
  // the contact; its times are seconds after `contact_time`. Empty for a miss.
  physics::Trajectory flight;
  // Landing (MODEL §5): the first time the struck ball's centre falls through z = 0 — on the
  // table or not — unless it hits the net first or does not come down within 3 s.
  bool landed = false;
  bool hit_net = false;                  // it hit the net before landing
  Vec2 landing = Vec2::Zero();           // [m] (zero unless landed)
  Vec3 landing_velocity = Vec3::Zero();  // [m/s]
  double flight_time = 0.0;              // contact to landing [s]
  bool on_opponent_half = false;         // landed on the opponent's half of the table (edges count)
};

// Default racket radius [m] (issue 5).
inline constexpr double kRacketRadius = 0.075;
// How far from the racket's strike time the meeting is looked for [s].
inline constexpr double kMeetingWindow = 0.1;

// Strikes the ball with the racket the robot actually swings.
// - The ball flies in the world (quadratic drag, `coefficients.flight`) from `ball_at_t0`, the
//   true state just after its bounce on the robot's half at t = 0, with no further events: a
//   ball that falls back through z = 0 before reaching the racket has bounced twice
//   (kBouncedFirst).
// - The racket moves at constant velocity through its strike state: p_r(t) = position +
//   velocity·(t − time). Its face is the plane through p_r(t) with normal n(ψ, θ).
// - The meeting is the first time in [max(0, time − kMeetingWindow), time + kMeetingWindow] at
//   which the ball's centre falls through the face: the plane through the racket's centre with
//   normal n(ψ, θ) (MODEL §8; for ψ = θ = 0, its y plane), found on the flight's dense output
//   (physics::WorldFlight::first_fall, a graze inside one step included) to the flight's event
//   tolerance, 1e-7 s by default.
// - A contact point farther than `racket_radius` (within the face's plane) from the racket's
//   centre then is a miss (kOffRacket); else MODEL §4's contact with n and the racket's
//   velocity and the world's racket coefficients, then physics::simulate in the world model with
//   the world's table contact for 3 s.
// With zero actuator error and the racket at predict_world's meeting point at T, the meeting is
// at T (to 1e-7 s) and the landing is predict_world's. `with_flight` false skips the struck
// ball's 3 s flight (`flight` stays empty; the landing is found all the same): for a robot that
// only asks where a swing would land.
ExecutedStrike execute_strike(const WorldCoefficients& coefficients, const BallState& ball_at_t0,
                              const robot::Strike& racket, const physics::TableParams& table,
                              double racket_radius = kRacketRadius, bool with_flight = true);

}  // namespace pingpong::world
