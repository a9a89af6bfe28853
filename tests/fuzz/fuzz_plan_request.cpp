// POST /api/plan and `pingpong plan`: the request decoder. A decoded request must be one the
// planner accepts (finite ball, target near the table, a bounded swarm).
#include <cmath>

#include "server/api/plan_api.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  fuzz::with_json(data, size, [](const api::json& value) {
    const api::PlanJob job = api::decode_plan(value);
    const auto& r = job.request;
    if (!r.ball.position.allFinite() || !r.ball.velocity.allFinite() || !r.ball.spin.allFinite() ||
        !r.target.allFinite() || r.objectives.size() > planner::kMaxObjectives ||
        static_cast<long>(r.options.swarm) * (r.options.iterations + 1) >
            api::kMaxPlannerEvaluations) {
      std::abort();
    }
  });
  return 0;
}
