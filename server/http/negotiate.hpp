// Content negotiation for the routes that also answer CSV (issue 18's exports): `?format=csv`
// or `?format=json` decides (a link cannot set Accept); without it the Accept header does:
// text/csv (or text/*) preferred over application/json → CSV; application/json,
// application/*, */* or no Accept → JSON; anything else (image/png alone) → 406. A q of 0
// refuses a type; the higher q wins, JSON on a tie.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include "server/http/types.hpp"

namespace pingpong::http {

enum class Format { kJson, kCsv };

// FieldError("format", …) for a format that is neither; ApiError 406 for an Accept that allows
// neither.
Format negotiate(const Request& req, const std::map<std::string, std::string>& query);

// Content-Disposition of a CSV download: attachment; filename="<name>".
std::string attachment(std::string_view filename);

}  // namespace pingpong::http
