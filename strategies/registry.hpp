// Creates strategies by name from validated JSON parameters.
//
// Registration: each strategy lives in one .cpp file that defines a `register_*` function
// calling Registry::add; builtin.cpp lists those functions in one place and
// Registry::global() calls register_builtin_strategies() on first use. There are no static
// registrar objects, so nothing depends on the linker keeping an otherwise unreferenced object
// file of the static library. Adding a strategy: one new file, one line in builtin.cpp.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "strategies/strategy.hpp"

namespace pingpong::strategies {

// Validated parameter values: every parameter of the schema, defaults filled in.
class ParamValues {
 public:
  // The value of a schema parameter; throws std::out_of_range for a name not in the schema.
  double get(std::string_view name) const;
  void set(std::string name, double value) { values_[std::move(name)] = value; }
  const std::map<std::string, double, std::less<>>& values() const { return values_; }
  nlohmann::json to_json() const;  // {"name": value, ...}

 private:
  std::map<std::string, double, std::less<>> values_;
};

class Registry {
 public:
  // Builds the strategy from validated values; may throw ParamError for constraints that
  // involve several parameters (naming one of them, "params.<field>").
  using Factory = std::function<std::unique_ptr<Strategy>(const ParamValues&)>;

  struct Entry {
    std::string name;
    std::string description;
    std::vector<ParamSpec> schema;
    Factory factory;
  };

  // The process-wide registry, holding the built-in strategies (thread-safe initialisation).
  static Registry& global();

  // Throws std::invalid_argument for a duplicate or empty name, a duplicate parameter, or a
  // schema whose default lies outside [min, max] (programming errors, not user input).
  void add(std::string name, std::string description, std::vector<ParamSpec> schema,
           Factory factory);

  // `params`: a JSON object (null counts as empty); each member must be a schema parameter, a
  // finite number within [min, max]. Throws ParamError naming "strategy" (unknown name),
  // "params" (not an object) or "params.<field>" (unknown, not a number, out of range).
  std::unique_ptr<Strategy> create(std::string_view name, const nlohmann::json& params) const;

  // Validates and fills in the defaults without creating anything (same errors as create).
  ParamValues validate(std::string_view name, const nlohmann::json& params) const;

  bool contains(std::string_view name) const;
  std::vector<std::string> names() const;  // sorted
  // Throw ParamError("strategy", ...) for an unknown name.
  const Entry& entry(std::string_view name) const;
  const std::vector<ParamSpec>& schema(std::string_view name) const { return entry(name).schema; }
  const std::string& description(std::string_view name) const {
    return entry(name).description;
  }

 private:
  std::map<std::string, Entry, std::less<>> entries_;
};

// Registers random, corner and spin-heavy (builtin.cpp: the one list of built-ins).
void register_builtin_strategies(Registry& registry);

// Shared by the built-ins: the schema's values as a JSON object, in schema order.
nlohmann::json params_to_json(const std::vector<ParamSpec>& schema, const ParamValues& values);

}  // namespace pingpong::strategies
