// A training drill program (POST /api/training-sessions, `pingpong train --drill`): a decoded
// drill is one the drill runner accepts.
#include "engine/match/drill.hpp"
#include "server/api/drill_api.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  fuzz::with_json(data, size, [](const api::json& value) {
    const match::Drill drill = api::decode_drill(value);
    if (!match::validate(drill).empty()) std::abort();
  });
  return 0;
}
