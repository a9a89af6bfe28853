// The history's query strings (GET /api/matches, …/rallies, /api/training-sessions, /api/stats):
// parameters → the store's MatchFilter / PageRequest / StatsQuery. FieldError names the
// parameter ("page_size: must be 1–200"). The answers are encoded by history_api.hpp.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include "server/api/json_util.hpp"
#include "server/store/store.hpp"

namespace pingpong::api {

// Query-string parameters, already percent-decoded: name → value.
using QueryParams = std::map<std::string, std::string>;

// GET /api/matches: strategy, opponent, result (won | lost), status, from, to (ISO dates or
// times), page_size, page_token. An unknown parameter is a FieldError naming it.
store::MatchFilter decode_match_filter(const QueryParams& query);
// page_size (1–200, default 50) and page_token; any other parameter is a FieldError.
store::PageRequest decode_page(const QueryParams& query);
// by = strategy | opponent (absent: both); any other parameter is a FieldError.
store::StatsBy decode_stats_by(const QueryParams& query);
// GET /api/stats: by, and from / to as GET /api/matches' (started_at in [from, to]).
store::StatsQuery decode_stats_query(const QueryParams& query);

// An ISO 8601 date ("2026-12-13") or UTC time ("2026-12-13T05:44", "…:53", "…:53.123", with or
// without "Z"; "+00:00" allowed) to the form store::format_time writes. A date is the day's first
// millisecond, or its last with `end_of_day`. FieldError(field, …) when it is not one.
std::string normalize_time(std::string_view text, const std::string& field, bool end_of_day);

}  // namespace pingpong::api
