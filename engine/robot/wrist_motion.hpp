// The wrist's two rotary axes (MODEL §8 rule 5): yaw ψ and pitch θ of the racket's face. Each
// axis moves rest to rest, time-optimally within its rate and acceleration limits (a triangle or
// a trapezoid, engine/robot/motion.hpp's rest_to_rest), from its current angle (at rest) starting
// now, and must be at rest at its strike angle `settle_time` before the strike; it holds that
// angle through the contact and the follow-through, then returns to 0 (the ready pose) with the
// linear axes' return. The axes are independent, so each is checked on its own, yaw first.
#pragma once

#include "engine/robot/motion.hpp"

namespace pingpong::robot {

// The time the rotary axis needs to turn by |distance| from rest to rest [s].
double rotary_move_time(const RotaryAxis& axis, double distance);

// Is `angle` within rotary axis k's travel (0 yaw, 1 pitch)? Else the refusal naming it
// (kYawAxis + k, workspace, the radians past the limit). check_wrist_angles: both, yaw first.
Feasibility check_wrist_angle(const Wrist& wrist, int k, double angle);
Feasibility check_wrist_angles(const Wrist& wrist, const Vec2& angles);

// Can the wrist go from `from` (at rest, now) to `to` within `available` seconds (the strike's
// time from now less the settle time)? The first failing axis (kYawAxis, kPitchAxis) and limit:
//   workspace     |angle| over the axis's limit, of `from` or `to` [rad];
//   acceleration  even at unlimited rate the move needs more than max_acceleration: the excess of
//                 the least peak acceleration, 4·d / available² [rad/s²] (available ≤ 0 counts
//                 as 1 ms);
//   velocity      within max_acceleration the move needs a peak rate over max_rate: the excess of
//                 that least peak rate [rad/s].
Feasibility check_wrist(const Wrist& wrist, const Vec2& from, const Vec2& to, double available);

// The wrist's motion for a strike at `strike_time` (from now) whose follow-through ends at
// `stop_time`: the moves from `from` to `to` starting now, the hold, and the return to 0 from
// `stop_time`. Returns the time both axes are back at 0 [s from now]. Call it only for a
// feasible check_wrist.
double plan_wrist(const Wrist& wrist, const Vec2& from, const Vec2& to, double stop_time,
                  std::array<AxisMotion, 2>* rotary);

// check_motion's counterpart for the wrist: every segment within the rate and acceleration
// limits, every angle within the travel, and the wrist at rest at the strike angles from
// `settle_time` before `strike_time` through `stop_time`, ending at rest.
Feasibility check_wrist_motion(const Wrist& wrist, const std::array<AxisMotion, 2>& rotary,
                               double strike_time, double stop_time, const Vec2& strike_angles,
                               double tolerance = 1e-9);

}  // namespace pingpong::robot
