// The statuses a stored match or training session can have, and the results GET /api/matches
// filters by: the query decoder checks against them and the OpenAPI document lists them.
#pragma once

#include <string_view>

namespace pingpong::store {

inline constexpr std::string_view kMatchStatuses[] = {"running", "finished", "stopped", "aborted"};
inline constexpr std::string_view kSessionStatuses[] = {"running", "finished", "aborted"};
inline constexpr std::string_view kMatchResults[] = {"won", "lost"};

}  // namespace pingpong::store
