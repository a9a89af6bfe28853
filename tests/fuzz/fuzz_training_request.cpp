// POST /api/training-sessions: the TrainingRequest decoder, then the strategy and the drill's
// configuration as TrainingService::start makes them (match_setup.hpp; the drill is not run). A
// decoded request holds a drill the runner accepts and a registered strategy whose full
// parameters validate again; the configuration holds the request's drill and seed.
#include "server/service/match_setup.hpp"
#include "server/service/requests.hpp"
#include "tests/fuzz/fuzz_strategy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  fuzz::with_json(data, size, [](const api::json& value) {
    const service::TrainingRequest request = service::decode_training_request(value);
    if (!match::validate(request.drill).empty()) std::abort();
    if (request.preset != "default" && request.preset != "paper") std::abort();
    fuzz::make_request_strategy(request.strategy, request.params);
    const std::uint64_t seed = request.seed.value_or(0);
    const match::DrillConfig config =
        service::make_drill_config(request.drill, request.preset, seed, request.robot.model,
                                   request.sensing);
    if (!match::validate(config.robot.sensing).empty()) std::abort();
    if (config.seed != seed || config.drill.balls.size() != request.drill.balls.size()) {
      std::abort();
    }
  });
  return 0;
}
