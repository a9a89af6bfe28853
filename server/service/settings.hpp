// The server's current settings (issue 8): each strategy's configuration and the coach's
// objective terms, loaded from the store at construction and saved to it on every change (on a
// shared PostgreSQL the other servers are told, and reload).
// Thread-safe.
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "engine/planner/strike.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::store { class Store; }

namespace pingpong::service {

// Called by a change with the current representation's entity tag (etag_of, etag.hpp), under
// the settings' lock and before the body is looked at: it throws to refuse the change (the HTTP
// layer's If-Match, answered 412), so that no other change can come between the check and the
// write. Empty: no precondition.
using Precondition = std::function<void(const std::string& current_etag)>;

class Settings {
 public:
  // `store` must outlive the Settings; nullptr keeps everything in memory (defaults).
  explicit Settings(store::Store* store);

  // docs/api.md Strategy: {"name", "description", "parameters": [...], "config": {...}}.
  // ApiError 404 for an unknown name.
  api::json strategy(const std::string& name) const;
  // {"strategies": [Strategy, …]}, sorted by name.
  api::json strategies() const;
  // Body {"params": {…}}: validated by the strategies::Registry (FieldError "params.<field>"),
  // defaults filled in, saved to the store. Answers the new Strategy. ApiError 404 unknown name.
  // `check` gets the ETag of strategy(name) as it stands before the change.
  api::json put_strategy_config(const std::string& name, const api::json& body,
                                const Precondition& check = {});
  // The strategy's current configuration (every parameter). ApiError 404 unknown name.
  api::json strategy_config(const std::string& name) const;

  // {"objectives": [Objective, …], "updated_at": string | null}.
  api::json objectives() const;
  // Body {"objectives": [Objective, …]} (≤ 16, each as in the plan request; FieldError
  // "objectives[i].weight" …). Saved; answers as objectives(). `check` gets the ETag of
  // objectives() as it stands before the change.
  api::json put_objectives(const api::json& body, const Precondition& check = {});
  // The coach's objective terms, decoded (what a new match appends to every intent).
  std::vector<planner::Objective> objective_terms() const;
  // Reads the configurations and objectives from the store again (another server on a shared
  // database changed them; peer_feed.hpp). Nothing without a store.
  void reload();

 private:
  api::json strategy_locked(const std::string& name) const;  // mutex_ held
  api::json config_locked(const std::string& name) const;    // mutex_ held
  void tell_others() const;

  store::Store* store_;
  mutable std::mutex mutex_;
  std::map<std::string, api::json> configs_;  // name → params (defaults filled)
  api::json objectives_;                      // {"objectives", "updated_at"}
  std::vector<planner::Objective> terms_;
};

// Decodes {"objectives": [Objective, …]} (≤ planner::kMaxObjectives) as the plan request does;
// FieldErrors are prefixed with `field` ("objectives[1].quantity" or "payload.objectives…").
std::vector<planner::Objective> decode_objective_list(const api::json& body,
                                                      const std::string& prefix = "");
// The encoding is api::encode_objectives (server/api/plan_api.hpp).

}  // namespace pingpong::service
