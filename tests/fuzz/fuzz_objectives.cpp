// PUT /api/objectives and the WebSocket's set_objectives: the objective-list decoder. Decoded
// terms are within the limits and read back the same through their encoding.
#include <cmath>

#include "server/api/plan_api.hpp"
#include "server/service/settings.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  fuzz::with_json(data, size, [](const api::json& value) {
    const auto terms = service::decode_objective_list(value);
    if (terms.size() > planner::kMaxObjectives) std::abort();
    for (const auto& t : terms) {
      if (!std::isfinite(t.weight) || t.weight < 0.0 || t.weight > api::kMaxObjectiveWeight) {
        std::abort();
      }
    }
    api::json again;
    again["objectives"] = api::encode_objectives(terms);
    if (api::encode_objectives(service::decode_objective_list(again)) !=
        again["objectives"]) {
      std::abort();
    }
  });
  return 0;
}
