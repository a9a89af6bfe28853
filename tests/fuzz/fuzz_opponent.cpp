// An opponent profile (a name or a custom JSON profile), and its encoding read back.
#include "server/api/opponent_api.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  fuzz::with_json(data, size, [](const api::json& value) {
    const match::OpponentProfile p = api::decode_opponent(value);
    // What the server reports about a profile must read back as the same profile.
    const api::json encoded = api::encode_opponent(p);
    const api::json again = api::encode_opponent(api::decode_opponent(encoded));
    if (encoded != again) std::abort();
  });
  return 0;
}
