// The store's answers as the REST API encodes them (server/api/history_api.hpp), for the store's
// tests: they check the rows through docs/api.md's JSON, as before the store answered typed rows.
#pragma once

#include <cstdint>

#include "server/api/history_api.hpp"
#include "server/store/store.hpp"

namespace pingpong::store::testing {

using api::json;

inline json get_match_json(const Store& s, std::int64_t id, bool include_rallies = false) {
  return api::match_json(s, id, include_rallies);
}

inline json list_matches_json(const Store& s, const MatchFilter& f) {
  return api::store_call([&] { return api::encode_match_page(s.list_matches(f)); });
}

inline json list_rallies_json(const Store& s, std::int64_t id, const PageRequest& page) {
  return api::store_call([&] { return api::encode_rally_page(s.list_rallies(id, page)); });
}

inline json list_training_sessions_json(const Store& s, const PageRequest& page) {
  return api::store_call(
      [&] { return api::encode_training_session_page(s.list_training_sessions(page)); });
}

inline json get_training_session_json(const Store& s, std::int64_t id) {
  return api::training_session_json(s, id);
}

inline json stats_json(const Store& s, StatsBy by = StatsBy::kBoth) {
  return api::stats_json(s, StatsQuery{by, {}, {}});
}

inline json objectives_json(const Store& s) { return api::encode_objectives(s.objectives()); }

// `list`: a JSON array of Objective objects.
inline json put_objectives_json(Store& s, const json& list) {
  std::vector<ObjectiveRecord> records;
  for (const json& o : list) {
    records.push_back({o.at("quantity").get<std::string>(), o.at("goal").get<std::string>(),
                       o.at("weight").get<double>()});
  }
  return api::encode_objectives(s.put_objectives(records));
}

}  // namespace pingpong::store::testing
