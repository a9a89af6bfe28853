// The SQL of a MatchFilter (GET /api/matches' filters), shared by the paged list and the
// export query. Internal to server/store.
#pragma once

#include <string>
#include <vector>

#include "server/store/store.hpp"

namespace pingpong::store {

// " AND strategy = ? AND …" for the filter's non-empty members (its page aside), with their
// values appended to `args` in order. BadQuery("result" | "status", …) for a bad value.
std::string match_filter_sql(const MatchFilter& filter, std::vector<std::string>* args);

}  // namespace pingpong::store
