// Shared by the targets of the service requests (match, training, the WebSocket's set_strategy):
// the strategy a decoded request names, made as the services make it.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "server/service/match_setup.hpp"
#include "strategies/registry.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace pingpong::fuzz {

// `name` must be registered (the decoder checked it). Absent `params` stand for the service's
// stored config, here the registry's defaults (null). The strategy's full parameters (what the
// store keeps) must validate again. FieldErrors are make_strategy's, `prefix` before the field.
inline std::unique_ptr<strategies::Strategy> make_request_strategy(
    const std::string& name, const std::optional<api::json>& params,
    const std::string& prefix = "") {
  const auto& registry = strategies::Registry::global();
  if (!registry.contains(name)) std::abort();
  const api::json given = params.value_or(api::json(nullptr));
  auto strategy = service::make_strategy(name, nlohmann::json::parse(given.dump()), prefix);
  if (!strategy) std::abort();
  must_not_throw("the strategy's own parameters",
                 [&] { registry.validate(name, strategy->params()); });
  return strategy;
}

}  // namespace pingpong::fuzz
