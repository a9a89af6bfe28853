// The store's side of the REST layer: query-string parameters → MatchFilter / PageRequest /
// StatsBy (FieldError names the parameter: "page_size: must be 1–200"), and ISO 8601 UTC times.
// The JSON answers themselves come from Store's queries (store.hpp), already docs/api.md's.
#pragma once

#include <chrono>
#include <map>
#include <string>
#include <string_view>

#include "server/store/store.hpp"

namespace pingpong::store {

// Query-string parameters, already percent-decoded: name → value.
using QueryParams = std::map<std::string, std::string>;

// GET /api/matches: strategy, opponent, result (won | lost), status, from, to (ISO dates or
// times), page_size, page_token. An unknown parameter is a FieldError naming it.
MatchFilter decode_match_filter(const QueryParams& query);
// page_size (1–200, default 50) and page_token; any other parameter is a FieldError.
PageRequest decode_page(const QueryParams& query);
// by = strategy | opponent (absent: both); any other parameter is a FieldError.
StatsBy decode_stats_by(const QueryParams& query);

// "2026-12-13T05:44:53.123Z" (UTC, milliseconds).
std::string format_time(std::chrono::system_clock::time_point t);
// An ISO 8601 date ("2026-12-13") or UTC time ("2026-12-13T05:44", "…:53", "…:53.123", with or
// without "Z"; "+00:00" allowed) to the form format_time writes. A date is the day's first
// millisecond, or its last with `end_of_day`. FieldError(field, …) when it is not one.
std::string normalize_time(std::string_view text, const std::string& field, bool end_of_day);

}  // namespace pingpong::store
