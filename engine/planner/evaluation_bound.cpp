#include "engine/planner/evaluation_bound.hpp"

#include <algorithm>
#include <limits>

namespace pingpong::planner {

long evaluation_bound(const PlannerOptions& o, int dims, bool warm_start) {
  // In double: the options a C++ caller may set are not range-checked, and a product of ints can
  // overflow a long long; every value the API allows is far below 2^53, so it stays exact.
  const double swarm = std::max(o.swarm, 0);
  const double iterations = std::max(o.iterations, 0);
  const double refine_iterations = std::max(o.refine_iterations, 0);
  const double per_refine_iteration = 2.0 * dims + 10.0;
  const double refinement = 1.0 + refine_iterations * per_refine_iteration;  // refine()
  const double starts = std::clamp(o.refine_starts, 1, 8);
  const double one_search =
      swarm * (iterations + 1.0) + (o.refine_iterations > 0 ? starts * (1.0 + refinement) : 0.0);
  const double restarts = std::max(o.max_restarts, 0);
  double total = (restarts + 1.0) * one_search + restarts;
  if (warm_start) total += 1.0 + (o.refine_iterations > 0 ? refinement : 0.0);
  if (o.compensate && o.compensate_iterations > 0 && !o.serve) {
    total += one_search + 2.0 * o.compensate_iterations * 2.0 * dims + 1.0;
  }
  constexpr double kMax = static_cast<double>(std::numeric_limits<long>::max() / 2);
  return total >= kMax ? std::numeric_limits<long>::max() : static_cast<long>(total);
}

}  // namespace pingpong::planner
