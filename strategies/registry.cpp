#include "strategies/registry.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace pingpong::strategies {

namespace {

std::string format_number(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

}  // namespace

double ParamValues::get(std::string_view name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw std::out_of_range("no parameter " + std::string(name));
  return it->second;
}

nlohmann::json ParamValues::to_json() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [k, v] : values_) out[k] = v;
  return out;
}

nlohmann::json params_to_json(const std::vector<ParamSpec>& schema, const ParamValues& values) {
  nlohmann::json out = nlohmann::json::object();
  for (const ParamSpec& spec : schema) out[spec.name] = values.get(spec.name);
  return out;
}

Registry& Registry::global() {
  static Registry registry = [] {
    Registry r;
    register_builtin_strategies(r);
    return r;
  }();
  return registry;
}

void Registry::add(std::string name, std::string description, std::vector<ParamSpec> schema,
                   Factory factory) {
  if (name.empty()) throw std::invalid_argument("strategy name is empty");
  if (entries_.contains(name)) throw std::invalid_argument("strategy registered twice: " + name);
  if (!factory) throw std::invalid_argument("strategy " + name + " has no factory");
  std::set<std::string> seen;
  for (const ParamSpec& spec : schema) {
    if (spec.name.empty() || !seen.insert(spec.name).second) {
      throw std::invalid_argument("strategy " + name + ": empty or duplicate parameter '" +
                                  spec.name + "'");
    }
    if (!std::isfinite(spec.min) || !std::isfinite(spec.max) || spec.min > spec.max ||
        !(spec.default_value >= spec.min && spec.default_value <= spec.max)) {
      throw std::invalid_argument("strategy " + name + ": parameter " + spec.name +
                                  " has a default outside [min, max]");
    }
  }
  Entry entry{name, std::move(description), std::move(schema), std::move(factory)};
  entries_.emplace(std::move(name), std::move(entry));
}

bool Registry::contains(std::string_view name) const { return entries_.find(name) != entries_.end(); }

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  out.reserve(entries_.size());
  for (const auto& [name, entry] : entries_) out.push_back(name);
  return out;
}

const Registry::Entry& Registry::entry(std::string_view name) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) {
    throw ParamError("strategy", "unknown strategy '" + std::string(name) + "' (known: " +
                                     join_names(names()) + ")");
  }
  return it->second;
}

ParamValues Registry::validate(std::string_view name, const nlohmann::json& params) const {
  const Entry& e = entry(name);
  if (!params.is_null() && !params.is_object()) {
    throw ParamError("params", "must be an object");
  }
  ParamValues values;
  for (const ParamSpec& spec : e.schema) values.set(spec.name, spec.default_value);
  if (params.is_null()) return values;
  for (const auto& [key, value] : params.items()) {
    const std::string field = "params." + key;
    const ParamSpec* spec = nullptr;
    for (const ParamSpec& s : e.schema) {
      if (s.name == key) spec = &s;
    }
    if (spec == nullptr) {
      std::vector<std::string> known;
      for (const ParamSpec& s : e.schema) known.push_back(s.name);
      throw ParamError(field, "unknown parameter of strategy '" + e.name + "' (known: " +
                                  join_names(known) + ")");
    }
    if (!value.is_number()) throw ParamError(field, "must be a number");
    const double v = value.get<double>();
    if (!std::isfinite(v)) throw ParamError(field, "must be finite");
    if (v < spec->min || v > spec->max) {
      throw ParamError(field, "must be within [" + format_number(spec->min) + ", " +
                                  format_number(spec->max) + "]" +
                                  (spec->unit.empty() || spec->unit == "-" ? "" : " " + spec->unit) +
                                  ", got " + format_number(v));
    }
    values.set(spec->name, v);
  }
  return values;
}

std::unique_ptr<Strategy> Registry::create(std::string_view name,
                                           const nlohmann::json& params) const {
  const ParamValues values = validate(name, params);
  return entry(name).factory(values);
}

}  // namespace pingpong::strategies
