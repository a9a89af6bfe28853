// POST /api/simulate and `pingpong simulate`: the request decoder, within its limits.
#include "server/api/simulate_api.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  fuzz::with_json(data, size, [](const api::json& value) {
    const api::SimulateRequest r = api::decode_simulate(value);
    if (!r.ball.position.allFinite() || !r.ball.velocity.allFinite() ||
        !(r.params.duration <= api::kMaxDuration) || r.times.size() > api::kMaxTimes) {
      std::abort();
    }
  });
  return 0;
}
