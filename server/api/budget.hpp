// What a caller without the coach token may ask of POST /api/plan and /api/simulate: a plan of at
// most `max_evaluations` cost evaluations (planner::evaluation_bound for the request's robot,
// each evaluation counted 1 + 2 × its components times with a sensitivity term), a simulation of
// at most `max_sim_seconds` of flight. Beyond it a BudgetError: 403 naming the field to lower, with the limit and the
// request's value. With the token only the decoders' own maxima apply. The limits themselves
// are the server's settings (AnonymousLimits, server/app/context.hpp).
#pragma once

#include <string>

#include "server/api/errors.hpp"
#include "server/api/plan_api.hpp"
#include "server/api/simulate_api.hpp"

namespace pingpong::api {

// 403 "/problems/over-budget": `field` is the member to lower, `limit` the budget, `requested`
// what the request would take (the router adds both to the problem document).
class BudgetError : public ApiError {
 public:
  BudgetError(std::string field, std::string detail, double limit, double requested)
      : ApiError(403, "Over the budget without the coach token", std::move(detail),
                 std::move(field)),
        limit_(limit),
        requested_(requested) {}
  double limit() const { return limit_; }
  double requested() const { return requested_; }

 private:
  double limit_;
  double requested_;
};

// The most cost evaluations `job` may spend (planner::evaluation_bound for its robot's strike
// components), times 1 + 2 × those components when it has a sensitivity term (an objective, or
// planner.robustness): each of its evaluations then flies up to that many landings.
long plan_evaluation_bound(const PlanJob& job);

// BudgetError when over; the field is the one whose return to its preset's value lowers the
// estimate most (planner.iterations, planner.swarm, planner.refine_iterations, compensate,
// planner.robustness; objectives when dropping its sensitivity terms does), or
// planner.preset when none is set and the preset alone is over.
void check_plan_budget(const PlanJob& job, long max_evaluations);
// BudgetError on "duration" when it is over `max_seconds`.
void check_simulate_budget(const SimulateRequest& request, double max_seconds);

}  // namespace pingpong::api
