// Internal to strategies/: what the built-in strategies share. Not part of the public API.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "strategies/registry.hpp"

namespace pingpong::strategies::detail {

// The table the built-ins aim at: the standard ITTF table of MODEL §1.
inline const physics::TableParams kTable{};

// A strategy holding its name, schema and validated values.
class ConfiguredStrategy : public Strategy {
 public:
  ConfiguredStrategy(std::string_view name, const std::vector<ParamSpec>& schema,
                     ParamValues values)
      : name_(name), schema_(schema), values_(std::move(values)) {}
  std::string_view name() const override { return name_; }
  const std::vector<ParamSpec>& schema() const override { return schema_; }
  nlohmann::json params() const override { return params_to_json(schema_, values_); }

 protected:
  double value(std::string_view param) const { return values_.get(param); }

 private:
  std::string_view name_;
  const std::vector<ParamSpec>& schema_;  // a function-local static of the strategy's file
  ParamValues values_;
};

// One per built-in strategy file; listed in builtin.cpp.
void register_random(Registry& registry);
void register_corner(Registry& registry);
void register_spin_heavy(Registry& registry);

}  // namespace pingpong::strategies::detail
