#include "server/service/settings.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>

#include "server/api/errors.hpp"
#include "server/api/history_api.hpp"
#include "server/api/plan_api.hpp"
#include "server/service/etag.hpp"
#include "server/store/store.hpp"
#include "strategies/registry.hpp"

namespace pingpong::service {

namespace {

api::json to_ordered(const nlohmann::json& j) { return api::json::parse(j.dump()); }
nlohmann::json to_plain(const api::json& j) { return nlohmann::json::parse(j.dump()); }

const strategies::Registry::Entry& entry_or_404(const std::string& name) {
  const auto& registry = strategies::Registry::global();
  if (!registry.contains(name)) throw api::not_found("no strategy named \"" + name + "\"");
  return registry.entry(name);
}

// Every parameter, defaults filled in, in schema order; FieldError "params.<field>".
api::json validated_params(const std::string& name, const api::json& params,
                           const std::string& prefix) {
  const auto& registry = strategies::Registry::global();
  try {
    const auto values = registry.validate(name, to_plain(params));
    return to_ordered(strategies::params_to_json(registry.schema(name), values));
  } catch (const strategies::ParamError& e) {
    throw api::FieldError(prefix + e.field(), e.reason());
  }
}

std::string iso_now() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch());
  const std::time_t secs = static_cast<std::time_t>(ms.count() / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(ms.count() % 1000));
  return buf;
}

}  // namespace

std::vector<planner::Objective> decode_objective_list(const api::json& body,
                                                      const std::string& prefix) {
  const std::string where = prefix.empty() ? "request" : prefix.substr(0, prefix.size() - 1);
  if (!body.is_object()) throw api::FieldError(where, "must be an object");
  api::ObjectReader r(body, where == "request" ? "" : where);
  const api::json& list = r.require("objectives");
  r.finish();
  const std::string field = prefix + "objectives";
  if (!list.is_array()) throw api::FieldError(field, "must be an array");
  if (list.size() > planner::kMaxObjectives) {
    throw api::FieldError(field, "at most " + std::to_string(planner::kMaxObjectives) +
                                     " objectives, got " + std::to_string(list.size()));
  }
  std::vector<planner::Objective> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    out.push_back(api::decode_objective(list[i], field + "[" + std::to_string(i) + "]"));
  }
  return out;
}

Settings::Settings(store::Store* store) : store_(store) {
  objectives_ = api::json{{"objectives", api::json::array()}, {"updated_at", nullptr}};
  reload();
}

void Settings::reload() {
  if (!store_) return;
  // Read under the lock, as put_* write under it: a change here cannot be overwritten by an
  // older read (this server skips its own notices, so nothing would reload it again).
  std::lock_guard lock(mutex_);
  std::map<std::string, api::json> configs;
  for (const auto& [name, params] : store_->strategy_configs()) {
    if (!strategies::Registry::global().contains(name)) continue;
    try {
      configs[name] = validated_params(name, params, "params.");
    } catch (const api::FieldError&) {
      // A stored configuration the current schema refuses: the defaults apply.
    }
  }
  api::json stored = api::encode_objectives(store_->objectives());
  std::vector<planner::Objective> terms;
  api::json objectives = api::json{{"objectives", api::json::array()}, {"updated_at", nullptr}};
  try {
    terms = decode_objective_list(api::json{{"objectives", stored.at("objectives")}});
    objectives = std::move(stored);
  } catch (const std::exception&) {
    terms.clear();  // unreadable stored objectives: none
  }
  configs_ = std::move(configs);
  objectives_ = std::move(objectives);
  terms_ = std::move(terms);
}

// The other servers on a shared database reload (peer_feed.hpp).
void Settings::tell_others() const {
  try {
    store_->send_notice("settings", "");
  } catch (const std::exception&) {
    // Only on SQLite's side of a misuse: a notice without a body always fits.
  }
}

api::json Settings::config_locked(const std::string& name) const {
  if (auto it = configs_.find(name); it != configs_.end()) return it->second;
  return validated_params(name, api::json::object(), "params.");
}

api::json Settings::strategy_config(const std::string& name) const {
  entry_or_404(name);
  std::lock_guard lock(mutex_);
  return config_locked(name);
}

api::json Settings::strategy_locked(const std::string& name) const {
  const auto& e = entry_or_404(name);
  api::json parameters = api::json::array();
  for (const auto& p : e.schema) {
    parameters.push_back({{"name", p.name},
                          {"description", p.description},
                          {"default", p.default_value},
                          {"min", p.min},
                          {"max", p.max},
                          {"unit", p.unit}});
  }
  return api::json{{"name", e.name},
                   {"description", e.description},
                   {"parameters", std::move(parameters)},
                   {"config", config_locked(name)}};
}

api::json Settings::strategy(const std::string& name) const {
  entry_or_404(name);
  std::lock_guard lock(mutex_);
  return strategy_locked(name);
}

api::json Settings::strategies() const {
  api::json list = api::json::array();
  for (const auto& name : strategies::Registry::global().names()) list.push_back(strategy(name));
  return api::json{{"strategies", std::move(list)}};
}

api::json Settings::put_strategy_config(const std::string& name, const api::json& body,
                                        const Precondition& check) {
  entry_or_404(name);
  std::lock_guard lock(mutex_);
  if (check) check(etag_of(strategy_locked(name)));
  if (!body.is_object()) throw api::FieldError("request", "must be an object");
  api::ObjectReader r(body, "");
  const api::json& params = r.require("params");
  r.finish();
  api::json config = validated_params(name, params, "");
  if (store_) {
    store_->put_strategy_config(name, config);
    tell_others();
  }
  configs_[name] = std::move(config);
  return strategy_locked(name);
}

api::json Settings::objectives() const {
  std::lock_guard lock(mutex_);
  return objectives_;
}

api::json Settings::put_objectives(const api::json& body, const Precondition& check) {
  std::lock_guard lock(mutex_);
  if (check) check(etag_of(objectives_));
  auto terms = decode_objective_list(body);
  const api::json list = api::encode_objectives(terms);
  if (store_) {
    objectives_ = api::encode_objectives(store_->put_objectives(store::objective_records(terms)));
    tell_others();
  } else {
    objectives_ = api::json{{"objectives", list}, {"updated_at", iso_now()}};
  }
  terms_ = std::move(terms);
  return objectives_;
}

std::vector<planner::Objective> Settings::objective_terms() const {
  std::lock_guard lock(mutex_);
  return terms_;
}

}  // namespace pingpong::service
