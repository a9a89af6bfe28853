// POST /api/matches: the MatchRequest decoder, then the strategy and the match configuration as
// MatchService::start makes them (match_setup.hpp). A decoded request names a registered strategy
// and an allowed pace and preset; the strategy's full parameters (what the store keeps) validate
// again; the configuration holds the request's rules and seed.
#include <string>

#include "server/api/opponent_api.hpp"
#include "server/service/match_setup.hpp"
#include "server/service/requests.hpp"
#include "tests/fuzz/fuzz_strategy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  fuzz::with_json(data, size, [](const api::json& value) {
    const service::MatchRequest request = service::decode_match_request(value);
    if (request.pace != "fast" && request.pace != "realtime") std::abort();
    if (request.preset != "default" && request.preset != "paper") std::abort();
    if (request.best_of < 0 || request.best_of > 99) std::abort();
    if (request.opponent_value.is_string() &&
        request.opponent.name != request.opponent_value.get<std::string>()) {
      std::abort();
    }
    fuzz::make_request_strategy(request.strategy, request.params);
    if (!request.opponent_value.is_string()) (void)api::encode_opponent(request.opponent);
    const std::uint64_t seed = request.seed.value_or(0);
    const match::MatchConfig config =
        service::make_match_config(request.opponent, request.best_of, request.preset, seed,
                                   request.robot.model, request.sensing);
    if (config.rules.best_of != request.best_of || config.seed != seed) std::abort();
    // A decoded sensing is one the engine accepts.
    if (!match::validate(config.sensing).empty()) std::abort();
    if (match::validate(config.rules)) std::abort();
  });
  return 0;
}
