// A strategy configuration (PUT /api/strategies/{name}/config, --strategy-params): the first
// byte picks the strategy, the rest is the parameters' JSON. Validated values are within the
// schema, and creating the strategy from them succeeds.
#include <cmath>

#include "strategies/registry.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  if (size == 0) return 0;
  const auto& registry = strategies::Registry::global();
  const auto names = registry.names();
  const std::string name = data[0] < 250 ? names[data[0] % names.size()] : "no-such-strategy";
  fuzz::with_json(data + 1, size - 1, [&](const api::json& value) {
    const nlohmann::json params = nlohmann::json::parse(value.dump());
    const strategies::ParamValues values = registry.validate(name, params);
    for (const auto& spec : registry.schema(name)) {
      const double v = values.get(spec.name);
      if (!std::isfinite(v) || v < spec.min || v > spec.max) std::abort();
    }
    if (!registry.create(name, params)) std::abort();
  });
  return 0;
}
