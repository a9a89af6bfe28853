// An upper bound on a plan's cost evaluations (StrikePlan::evaluations), from its options alone:
// what a server checks before it agrees to plan for someone it does not trust.
#pragma once

#include "engine/planner/strike_planner.hpp"

namespace pingpong::planner {

// At most this many cost evaluations does plan_strike spend on a request with these options and
// a strike vector of `dims` searched components (kPaperDims or kWristDims; the wrist's 6 is the
// safe guess when the robot is not known). Counted from strike_planner.cpp, every branch taken:
//   one search = swarm × (iterations + 1)                              (the swarm)
//              + starts × (2 + refine_iterations × (2·dims + 10))      (Gauss–Newton, if any)
//     starts = refine_starts clamped to 1…8; each refinement iteration: 2·dims finite
//     differences (central, without the tangents; with them dims − 2, along the null space),
//     at most 4 null-space steps and 6 Gauss–Newton step lengths;
//   (max_restarts + 1) searches, one evaluation between two of them;
//   with compensation (and not a serve): one more search, and 2 × compensate_iterations × 2·dims
//   linear evaluations + 1 (the world's own evaluations, at most 2 × (1 + 4 ×
//   compensate_iterations), are not counted in StrikePlan::evaluations either);
//   with a warm start: 1 + a refinement.
// Saturates at the largest long instead of overflowing.
long evaluation_bound(const PlannerOptions& options, int dims, bool warm_start = false);

}  // namespace pingpong::planner
