// A WebSocket client message (/ws): any bytes through the message decoder, then the payload of a
// coach command through the decoders the match service uses (set_objectives: the objective list;
// set_strategy: the strategy change and make_strategy with the "payload." prefix). A decoded
// message refers to a match id ≥ 1 or "all" (subscribe and unsubscribe only) and carries a token
// only in subscribe; the payloads' errors are named "payload…".
#include <string>

#include "server/service/requests.hpp"
#include "server/service/settings.hpp"
#include "server/api/ws_messages.hpp"
#include "tests/fuzz/fuzz_common.hpp"
#include "tests/fuzz/fuzz_strategy.hpp"

namespace {

// The payload decoders' FieldErrors must name a member of the payload.
template <typename Fn>
void payload_errors(Fn&& fn) {
  try {
    fn();
  } catch (const pingpong::api::FieldError& e) {
    if (e.field().rfind("payload", 0) != 0) {
      std::fprintf(stderr, "payload error not named payload…: %s\n", e.what());
      std::abort();
    }
    throw;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  using api::ClientMessageType;
  fuzz::expect_only_field_errors([&] {
    const api::ClientMessage m = api::decode_client_message(fuzz::as_text(data, size));
    if (m.match.all ? m.type != ClientMessageType::kSubscribe && m.type != ClientMessageType::kUnsubscribe
                    : m.match.id < 1) {
      std::abort();
    }
    if (m.token && m.type != ClientMessageType::kSubscribe) std::abort();
    if (!api::is_coach_command(m.type) && !m.payload.is_null()) std::abort();
    if (m.type == ClientMessageType::kSetObjectives) {
      payload_errors([&] {
        const auto terms = service::decode_objective_list(m.payload, "payload.");
        if (terms.size() > planner::kMaxObjectives) std::abort();
      });
    } else if (m.type == ClientMessageType::kSetStrategy) {
      payload_errors([&] {
        const service::StrategyChange change = service::decode_strategy_change(m.payload);
        fuzz::make_request_strategy(change.strategy, change.params, "payload.");
      });
    }
  });
  return 0;
}
