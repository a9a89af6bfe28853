// Contact of the ball with a moving plane (MODEL §4): one rule for racket and table.
#pragma once

#include <optional>

#include "engine/physics/types.hpp"

namespace pingpong::physics {

// The ball's state just after it strikes a plane with unit normal `normal` (pointing from the
// surface towards the ball) moving at `surface_velocity`. Position is unchanged (an impulse).
// No contact (nullopt) when the ball does not approach the plane: (v − u)·n ≥ 0.
//
// For the racket (n = +ŷ) this is the paper's eqs. (8)–(22) with MODEL §4's corrections:
// v_fy = −e·v_iy (eq. 10), v_iz in eq. (16), the factor 3/(2r) in eqs. (19)–(20), and the
// tangential impulse capped at (2/5)|slip| so that friction can stop the slip but never
// reverse it (the ball leaves rolling).
std::optional<BallState> apply_contact(const BallState& ball, const Vec3& normal,
                                       const Vec3& surface_velocity, const ContactParams& params);

// The racket (n = +ŷ, moving at `racket_velocity`) and the table (n = +ẑ, at rest).
std::optional<BallState> racket_contact(const BallState& ball, const Vec3& racket_velocity,
                                        const ContactParams& params = kRacketContact);
std::optional<BallState> table_contact(const BallState& ball,
                                       const ContactParams& params = kTableContact);

}  // namespace pingpong::physics
