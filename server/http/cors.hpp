// CORS (the Fetch standard's CORS protocol) for a dashboard served from another origin: off
// unless `pingpong serve --cors-origin ORIGIN` names origins; then exactly those get
// Access-Control-Allow-Origin (their own origin echoed, never "*") and a preflight answer.
// Credentials mode is never allowed (no Access-Control-Allow-Credentials): the coach token
// travels in an Authorization header that the page's script sets itself, which needs
// Access-Control-Allow-Headers, not credentials; the server sets no cookies.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/http/types.hpp"

namespace pingpong::http {

inline constexpr int kCorsMaxAge = 600;  // [s] a browser may cache a preflight answer

// An origin as --cors-origin takes it: "http" or "https", "://", a host, an optional ":port",
// nothing more (no path, no trailing "/", no "*"). Lower-cased; nullopt with `why` set when not.
std::optional<std::string> normalize_origin(std::string_view text, std::string* why);

// An OPTIONS request with Origin and Access-Control-Request-Method.
bool is_preflight(const Request& req);

// The answer to a preflight: 204 with Access-Control-Allow-Origin (the request's origin),
// -Methods (`methods`, the path's), -Headers (Authorization, Content-Type), -Max-Age and
// Vary: Origin when the origin is one of `origins`; else 403 problem+json without any
// Access-Control-* header; 404 when `methods` is empty (no such path: not an ok status, so the
// browser does not send the request).
Response preflight(const Request& req, const std::vector<std::string>& origins,
                   std::string_view methods);

// With CORS on (`origins` not empty): Vary: Origin on every answer, and for an allowed Origin
// Access-Control-Allow-Origin and -Expose-Headers (Location, Retry-After, WWW-Authenticate,
// Allow). Nothing when `origins` is empty.
void add_cors_headers(const Request& req, const std::vector<std::string>& origins, Response& res);

}  // namespace pingpong::http
