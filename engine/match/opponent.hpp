// The simulated opponent (issue 5): profiles, the chance of returning a ball, the choice of a
// return shot, and the shooting solves that make a return bounce where the opponent aims and a
// serve bounce legally, both in the world's flight model (MODEL §3–5).
//
// Frame (MODEL §1): the opponent plays from y > 0 and sends the ball towards the robot's half,
// y < 0. Nothing here reads a clock; every draw comes from the Rng passed in.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/physics/types.hpp"
#include "engine/core/random.hpp"

namespace pingpong::match {

using physics::BallState;
using physics::Vec3;
using Vec2 = Eigen::Vector2d;

enum class SpinKind { kTopspin, kBackspin, kSidespin, kFlat };

// "topspin", "backspin", "sidespin", "flat", and back (nullopt for any other name).
const char* to_string(SpinKind kind);
std::optional<SpinKind> spin_kind_from_string(const std::string& name);

// One shot of a repertoire: its spin type and the ranges the opponent draws from (uniformly).
struct ShotType {
  SpinKind kind = SpinKind::kFlat;
  double speed_min = 5.0;  // ball speed at its bounce on the robot's half, just before it [m/s]
  double speed_max = 7.0;  // [m/s]
  double spin_min = 0.0;   // spin magnitude leaving the racket [rad/s]
  double spin_max = 20.0;  // [rad/s]
  double weight = 1.0;     // relative frequency in the repertoire [-]
};

// Who the opponent is. The chance of returning a ball (return_probability) is
//   p = base · exp(−difficulty),   difficulty = a·|v| + b·|ω| + c·|x − stance.x|,
// and 0 when |x − stance.x| > reach. `reaction` is not part of p: the rally engine uses it (a
// ball that reaches the opponent sooner than `reaction` after the robot's strike is missed).
struct OpponentProfile {
  std::string name = "custom";
  double reach = 0.7;                 // lateral reach from the stance [m]
  double reaction = 0.25;             // time needed to react to a struck ball [s]
  double base = 0.9;                  // return probability of a trivial ball [-]
  double speed_coefficient = 0.05;    // a [1/(m/s)]
  double spin_coefficient = 0.0015;   // b [1/(rad/s)]
  double distance_coefficient = 0.6;  // c [1/m]
  double placement_error = 0.08;      // standard deviation of the bounce point, per axis [m]
  std::vector<ShotType> repertoire;
  Vec3 stance = Vec3(0.0, 1.8, 0.25);  // where they stand (their racket's usual height) [m]
};

// The built-in profiles (numbers documented in opponent.cpp). Every coefficient of a stronger
// profile is at least as favourable as the weaker one's (larger base and reach, smaller a, b, c),
// so on any ball advanced ≥ intermediate ≥ beginner; it also places more accurately and plays
// faster and with more spin.
OpponentProfile beginner();
OpponentProfile intermediate();
OpponentProfile advanced();

// The chance that the opponent returns `incoming`: the ball where they meet it (or at its
// bounce on their half; its x is compared with the stance).
double return_probability(const OpponentProfile& profile, const BallState& incoming);
// One draw (exactly one uniform01 from `rng`, whatever the outcome): true if they return it.
bool decide_return(const OpponentProfile& profile, const BallState& incoming, Rng& rng);

// What a return is meant to do: bounce at `bounce_point`, arriving there at `speed`, with the
// racket having given it `spin` (constant in flight).
struct ShotAim {
  Vec2 bounce_point = Vec2(0.0, -0.8);  // where it first meets z = 0, y < 0 [m]
  double speed = 6.0;                   // |v| just before that bounce [m/s]
  Vec3 spin = Vec3::Zero();             // [rad/s]
};

// Where choose_shot aims before the placement error: uniform over the robot's half, inset by
// `edge_margin` from the side and end lines and `net_margin` from the net.
struct TargetArea {
  double edge_margin = 0.15;  // [m]
  double net_margin = 0.35;   // [m]
};

// Picks a shot type from the repertoire (by weight), a speed and a spin magnitude (uniform in the
// type's ranges) and a bounce point (uniform over the target area, plus a normal error of
// placement_error per axis: it may land off the table, which is the opponent's error).
// Spin axes for a ball travelling towards −y (ω × v with v = (0, −v, 0)):
//   topspin  ω = (+w, 0, 0): ω × v = (0, 0, −wv), the ball dips;
//   backspin ω = (−w, 0, 0): it floats;
//   sidespin ω = (0, 0, ±w), the sign drawn: +w curves it towards +x;
//   flat     ω = (+w, 0, 0) with the type's (small) range: a light topspin.
// An empty repertoire plays flat 5–7 m/s, 0–20 rad/s.
ShotAim choose_shot(const OpponentProfile& profile, Rng& rng,
                    const physics::TableParams& table = {}, const TargetArea& area = {});

// The shooting solves' settings.
struct ShotSolveParams {
  double net_margin = 0.02;          // the ball's centre passes y = 0 at z ≥ h_net + this [m]
  double position_tolerance = 1e-3;  // converged: each bounce coordinate within this [m]
  double speed_tolerance = 1e-2;     // and the bounce speed within this [m/s]
  int max_iterations = 40;           // Newton iterations per starting guess
  double max_flight_time = 3.0;      // an arc that does not land within this fails [s]
  double max_launch_speed = 40.0;    // no solution faster than this leaving the racket [m/s]
  bool allow_high_arc = true;        // solve_shot may raise the arc to the high (lob) branch
  physics::ContactParams table_contact = physics::kTableContact;  // the serve's first bounce
};

// The ball's state leaving the opponent's racket at `hit_position` (y > 0, z > 0) such that, in
// the world's flight model with aim.spin, it first meets z = 0 at aim.bounce_point (y < 0) at
// aim.speed, clearing the net. Newton on the outgoing velocity with a forward-difference
// Jacobian, from a drag-free ballistic guess. With a fixed bounce speed there are two arcs, a low
// (fast, flat) one and a high one: the low one is tried first, and if it cannot clear the net by
// net_margin (or does not converge) the arc is raised to the high one (unless
// params.allow_high_arc is false: then nullopt, and a caller may redraw). nullopt when neither
// works (an aim too slow to reach, the ball flying into the net, …). Bounce points off the
// table are solved too (an out ball), only y < 0 is required.
std::optional<BallState> solve_shot(const physics::WorldFlightParams& world,
                                    const physics::TableParams& table, const Vec3& hit_position,
                                    const ShotAim& aim, const ShotSolveParams& params = {});

// A serve: the state leaving the server's racket at `toss_position` (behind the server's end
// line, |y| > half length; the server's side is the sign of its y) such that, in the world's
// flight model with `spin`, the ball bounces first on the server's half at depth first_bounce.y,
// then (after physics::table_contact) lands at `second_bounce` on the receiver's half, clearing
// the net by net_margin (no let). Three unknowns meet three equations: second_bounce exactly and
// first_bounce's y; first_bounce.x is only a hint: the first bounce lies where the line of flight
// towards second_bounce crosses that depth. Legality (first bounce on the table on the server's
// half, second on the receiver's, net cleared) is checked; nullopt when it fails or the solve
// does not converge. The 16 cm toss is the caller's (it chooses the toss height).
std::optional<BallState> solve_serve(const physics::WorldFlightParams& world,
                                     const physics::TableParams& table, const Vec3& toss_position,
                                     const Vec2& first_bounce, const Vec2& second_bounce,
                                     const Vec3& spin, const ShotSolveParams& params = {});

}  // namespace pingpong::match
