#include "server/http/router.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <exception>
#include <sstream>
#include <utility>

#include "server/api/budget.hpp"
#include "server/api/errors.hpp"
#include "server/auth/bearer.hpp"
#include "server/http/cors.hpp"
#include "server/http/preconditions.hpp"
#include "server/http/problem.hpp"
#include "server/http/rate_limit.hpp"
#include "server/http/static_files.hpp"
#include "server/store/errors.hpp"
#include "strategies/registry.hpp"

namespace pingpong::http {

namespace {

std::vector<std::string_view> split_path(std::string_view path) {
  std::vector<std::string_view> out;
  std::size_t start = 1;  // past the leading "/"
  while (start <= path.size()) {
    const auto end = std::min(path.find('/', start), path.size());
    out.push_back(path.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// Matches `path` against `pattern`; fills the {name} segments (percent-decoded).
bool match(std::string_view pattern, const std::vector<std::string_view>& segments,
           std::map<std::string, std::string>* params) {
  const auto parts = split_path(pattern);
  if (parts.size() != segments.size()) return false;
  std::map<std::string, std::string> found;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto p = parts[i];
    if (p.size() > 2 && p.front() == '{' && p.back() == '}') {
      if (segments[i].empty()) return false;
      auto decoded = percent_decode(segments[i]);
      if (!decoded) return false;
      found[std::string(p.substr(1, p.size() - 2))] = std::move(*decoded);
    } else if (p != segments[i]) {
      return false;
    }
  }
  if (params != nullptr) *params = std::move(found);
  return true;
}

std::string_view as_view(boost::beast::string_view s) { return {s.data(), s.size()}; }

Response unauthorized(const Request& req, std::string_view detail) {
  Response res = problem(401, detail, {}, req.version(), req.keep_alive());
  res.set(bhttp::field::www_authenticate, "Bearer realm=\"pingpong\"");
  return res;
}

using Token = auth::Bearer;

Token token_of(const Request& req, const AppContext& ctx) {
  const auto it = req.find(bhttp::field::authorization);
  if (it == req.end()) return auth::check_bearer(std::nullopt, ctx.coach_token);
  return auth::check_bearer(as_view(it->value()), ctx.coach_token);
}

// 304: the client's copy (If-None-Match) is the current one.
Response not_modified_response(const Request& req, const std::string& etag) {
  Response res{bhttp::status::not_modified, req.version()};
  res.set(bhttp::field::etag, etag);
  res.set(bhttp::field::cache_control, "no-store");
  res.keep_alive(req.keep_alive());
  return res;
}

// nullopt when the request may go on; else the 401 / 403 answer.
std::optional<Response> check_token(const Request& req, Token token) {
  switch (token) {
    case Token::kNone:
      return unauthorized(req,
                          "this request changes data: it needs \"Authorization: Bearer "
                          "<coach token>\"");
    case Token::kMalformed:
      return unauthorized(req, "the Authorization header must be \"Bearer <coach token>\"");
    case Token::kWrong:
      return problem(403, "the coach token is wrong", {}, req.version(), req.keep_alive());
    case Token::kRight:
      break;
  }
  return std::nullopt;
}

// nullopt when the client's bucket had a token (taken); else the 429 answer.
std::optional<Response> rate_limited(const Request& req, const AppContext& ctx,
                                     const ClientInfo& client) {
  if (ctx.rate_limiter == nullptr || client.admitted) return std::nullopt;
  const long wait = ctx.rate_limiter->take(client.key);
  if (wait == 0) return std::nullopt;
  const RateLimit& limit = ctx.rate_limiter->limit();
  std::ostringstream detail;
  detail << "more than " << limit.rate << " compute requests a second (bursts of " << limit.burst
         << ") from " << client.key << ": retry after " << wait
         << " s (the coach token is not limited)";
  Response res = problem(429, detail.str(), {}, req.version(), req.keep_alive(), {},
                         api::json{{"retry_after", wait}});
  res.set(bhttp::field::retry_after, std::to_string(wait));
  return res;
}

// A whole number as a JSON integer ("limit": 200000, not 200000.0).
api::json as_number(double x) {
  if (std::floor(x) == x && std::abs(x) < 9e15) return api::json(static_cast<long>(x));
  return api::json(x);
}

// GET's route answers HEAD.
bhttp::verb route_method(const Request& req) {
  return req.method() == bhttp::verb::head ? bhttp::verb::get : req.method();
}

std::pair<std::string_view, std::string_view> split_target(const Request& req) {
  const std::string_view target = as_view(req.target());
  const auto q = target.find('?');
  return {target.substr(0, q),
          q == std::string_view::npos ? std::string_view{} : target.substr(q + 1)};
}

bool is_api(std::string_view path) { return path == "/api" || path.starts_with("/api/"); }

// HEAD never has a body, not even an error's; its Content-Length is that of the GET's body.
void strip_head_body(const Request& req, Response& res) {
  if (req.method() == bhttp::verb::head && !res.body().empty()) {
    const auto length = res.body().size();
    res.body().clear();
    res.content_length(length);
  }
}

// What every answer gets last: Retry-After on a 503, the CORS headers, no body for HEAD.
void finish(const Request& req, const AppContext& ctx, Response& res) {
  if (res.result() == bhttp::status::service_unavailable &&
      res.find(bhttp::field::retry_after) == res.end()) {
    res.set(bhttp::field::retry_after, std::to_string(kRetryAfterUnavailable));
  }
  add_cors_headers(req, ctx.cors_origins, res);
  strip_head_body(req, res);
}

// A handler's non-JSON answer (a CSV export).
Response text_response(const Request& req, const Reply& reply) {
  Response res{static_cast<bhttp::status>(reply.status), req.version()};
  res.set(bhttp::field::content_type, reply.content_type);
  res.set(bhttp::field::cache_control, "no-store");
  if (!reply.disposition.empty()) res.set(bhttp::field::content_disposition, reply.disposition);
  res.keep_alive(req.keep_alive());
  res.body() = reply.text;
  res.prepare_payload();
  return res;
}

Response api_route(const Request& req, const AppContext& ctx, std::string_view path,
                   std::string_view query, const ClientInfo& client) {
  const auto segments = split_path(path);
  const bhttp::verb method = route_method(req);
  for (const Route& r : routes()) {
    std::map<std::string, std::string> params;
    if (r.method != method || !match(r.pattern, segments, &params)) continue;
    const Token token = token_of(req, ctx);
    if (r.write) {
      if (auto refused = check_token(req, token)) return std::move(*refused);
    }
    if (r.compute && token != Token::kRight) {
      if (auto refused = rate_limited(req, ctx, client)) return std::move(*refused);
    }
    try {
      Call call{req, ctx, std::move(params), parse_query(query), token == Token::kRight};
      Reply reply = r.handler(call);
      if (!reply.etag.empty() && not_modified(req, reply.etag))
        return not_modified_response(req, reply.etag);
      Response res = reply.content_type.empty() ? json_response(req, reply.status, reply.body)
                                                : text_response(req, reply);
      if (!reply.location.empty()) res.set(bhttp::field::location, reply.location);
      if (!r.doc.csv.empty()) res.set(bhttp::field::vary, "Accept");
      if (!reply.etag.empty()) res.set(bhttp::field::etag, reply.etag);
      return res;
    } catch (const PreconditionFailed& e) {
      Response res = problem(412, e.what(), {}, req.version(), req.keep_alive(), {},
                             api::json{{"etag", e.etag()}});
      res.set(bhttp::field::etag, e.etag());
      return res;
    } catch (const api::FieldError& e) {
      return problem(400, e.reason(), e.field(), req.version(), req.keep_alive());
    } catch (const strategies::ParamError& e) {
      return problem(400, e.reason(), e.field(), req.version(), req.keep_alive());
    } catch (const api::BudgetError& e) {
      std::string detail = e.what();
      if (token == Token::kWrong) detail += " (the Authorization header's token is not it)";
      return problem(e.status(), detail, e.field(), req.version(), req.keep_alive(), e.title(),
                     api::json{{"type", "/problems/over-budget"},
                               {"limit", as_number(e.limit())},
                               {"requested", as_number(e.requested())}});
    } catch (const api::ApiError& e) {
      if (e.status() >= 500)
        spdlog::error("{} {}: {}", as_view(req.method_string()), path, e.what());
      return problem(e.status(), e.what(), e.field(), req.version(), req.keep_alive(), e.title());
    } catch (const store::StoreUnavailable& e) {
      // The database cannot be reached for now (PostgreSQL restarting): neither the client's
      // fault nor a bug, and a retry may succeed. The reason (which names the database) is
      // logged, not sent.
      spdlog::error("{} {}: store: {}", as_view(req.method_string()), path, e.what());
      Response res = problem(503, "the database is unavailable (logged by the server); retry", {},
                             req.version(), req.keep_alive());
      res.set(bhttp::field::retry_after, "1");
      return res;
    } catch (const store::StoreError& e) {
      // A failure a retry would repeat (a failed statement, a file that cannot be opened).
      spdlog::error("{} {}: store: {}", as_view(req.method_string()), path, e.what());
      return problem(500, "the database failed (logged by the server)", {}, req.version(),
                     req.keep_alive());
    } catch (const std::exception& e) {
      spdlog::error("{} {}: internal error: {}", as_view(req.method_string()), path, e.what());
      return problem(500, "internal error (logged by the server)", {}, req.version(),
                     req.keep_alive());
    }
  }
  const std::string allow = allowed_methods(path);
  if (!allow.empty()) {
    Response res = problem(405,
                           "method " + std::string(as_view(req.method_string())) +
                               " is not allowed here; allowed: " + allow,
                           {}, req.version(), req.keep_alive());
    res.set(bhttp::field::allow, allow);
    return res;
  }
  return problem(404, "no such endpoint: " + std::string(path), {}, req.version(),
                 req.keep_alive());
}

Response dispatch(const Request& req, const AppContext& ctx, const ClientInfo& client) {
  const auto [path, query] = split_target(req);
  if (!ctx.cors_origins.empty() && is_preflight(req)) {
    return preflight(req, ctx.cors_origins, path == "/ws" ? "" : allowed_methods(path));
  }
  if (is_api(path)) {
    try {
      return api_route(req, ctx, path, query, client);
    } catch (const api::FieldError& e) {  // a malformed query string
      return problem(400, e.reason(), e.field(), req.version(), req.keep_alive());
    }
  }
  if (path == "/ws") {
    Response res = problem(426, "/ws is the WebSocket: send an upgrade request", {}, req.version(),
                           req.keep_alive());
    res.set(bhttp::field::upgrade, "websocket");
    return res;
  }
  if (req.method() != bhttp::verb::get && req.method() != bhttp::verb::head) {
    Response res = problem(405, "the dashboard's files are read only (GET, HEAD)", {},
                           req.version(), req.keep_alive());
    res.set(bhttp::field::allow, "GET, HEAD");
    return res;
  }
  return serve_static(req, ctx.web_root);
}

}  // namespace

api::json Call::body() const { return api::parse_json(req.body()); }

void Call::allow_query(std::initializer_list<std::string_view> allowed) const {
  for (const auto& [name, value] : query) {
    bool ok = false;
    for (const auto a : allowed) ok = ok || a == name;
    if (!ok) {
      std::string list;
      for (const auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw api::FieldError(name, "unknown query parameter" +
                                      (list.empty() ? std::string(" (this endpoint takes none)")
                                                    : " (known: " + list + ")"));
    }
  }
}

std::map<std::string, std::string> parse_query(std::string_view query) {
  std::map<std::string, std::string> out;
  std::size_t start = 0;
  while (start < query.size()) {
    const auto end = std::min(query.find('&', start), query.size());
    const auto pair = query.substr(start, end - start);
    start = end + 1;
    if (pair.empty()) continue;
    const auto eq = pair.find('=');
    const auto raw_key = pair.substr(0, eq);
    const auto raw_value = eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1);
    auto key = percent_decode(raw_key, true);
    if (!key) throw api::FieldError(std::string(raw_key), "malformed %-escape in the query");
    auto value = percent_decode(raw_value, true);
    if (!value) throw api::FieldError(*key, "malformed %-escape in the query");
    out[*key] = std::move(*value);
  }
  return out;
}

Response json_response(const Request& req, int status, const api::json& body) {
  Response res{static_cast<bhttp::status>(status), req.version()};
  res.set(bhttp::field::content_type, "application/json");
  res.set(bhttp::field::cache_control, "no-store");
  res.keep_alive(req.keep_alive());
  res.body() = api::dump_json(body);
  res.prepare_payload();
  return res;
}

std::string allowed_methods(std::string_view path) {
  if (!is_api(path)) return "GET, HEAD";
  const auto segments = split_path(path);
  std::string allow;
  auto add = [&allow](std::string_view name) {
    if (allow.find(name) == std::string::npos) {
      allow += (allow.empty() ? "" : ", ") + std::string(name);
    }
  };
  for (const Route& r : routes()) {
    if (!match(r.pattern, segments, nullptr)) continue;
    add(as_view(bhttp::to_string(r.method)));
    if (r.method == bhttp::verb::get) add("HEAD");
  }
  return allow;
}

std::optional<Response> admit(const Request& req, const AppContext& ctx, const ClientInfo& client) {
  if (ctx.rate_limiter == nullptr || client.admitted) return std::nullopt;
  try {
    const auto [path, query] = split_target(req);
    if (!is_api(path)) return std::nullopt;
    const auto segments = split_path(path);
    for (const Route& r : routes()) {
      if (r.method != route_method(req) || !match(r.pattern, segments, nullptr)) continue;
      if (!r.compute || token_of(req, ctx) == Token::kRight) return std::nullopt;
      auto refused = rate_limited(req, ctx, client);
      if (refused) finish(req, ctx, *refused);
      return refused;
    }
  } catch (const std::exception& e) {
    spdlog::error("rate limit: {}", e.what());
  }
  return std::nullopt;
}

Response unavailable(const Request& req, const AppContext& ctx, std::string_view detail,
                     int retry_after) {
  Response res = problem(503, detail, {}, req.version(), req.keep_alive());
  res.set(bhttp::field::retry_after, std::to_string(retry_after));
  finish(req, ctx, res);
  return res;
}

Response handle(const Request& req, const AppContext& ctx, const ClientInfo& client) {
  try {
    Response res = dispatch(req, ctx, client);
    finish(req, ctx, res);
    return res;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    Response res = problem(500, "internal error (logged by the server)", {}, req.version(), false);
    strip_head_body(req, res);
    return res;
  }
}

}  // namespace pingpong::http
