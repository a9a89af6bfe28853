// application/problem+json answers (RFC 9457): {"type", "title", "status", "detail", "field"}.
#pragma once

#include <string>
#include <string_view>

#include "server/api/json_util.hpp"
#include "server/http/types.hpp"

namespace pingpong::http {

// The standard title of an HTTP status ("Not Found"), and the problem type of that status
// ("/problems/not-found"; "about:blank" for a status without a slug of ours).
std::string_view status_title(int status);
std::string_view problem_type(int status);

// A problem answer. `field` is the request member at fault (omitted when empty); `title`
// defaults to the status's. `version` and `keep_alive` come from the request.
Response problem(int status, std::string_view detail, std::string_view field = {},
                 unsigned version = 11, bool keep_alive = true, std::string_view title = {});
// The same with extension members (RFC 9457 §3.2: "limit", …), added after the standard ones;
// a "type" among them replaces the status's.
Response problem(int status, std::string_view detail, std::string_view field, unsigned version,
                 bool keep_alive, std::string_view title, const api::json& members);

}  // namespace pingpong::http
