#include "server/http/router.hpp"

#include <spdlog/spdlog.h>

#include <exception>

#include "server/api/errors.hpp"
#include "server/http/problem.hpp"
#include "server/http/static_files.hpp"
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

// Compares without an early exit, so the time does not tell how much of a token was right.
bool same_token(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = static_cast<unsigned char>(diff | (a[i] ^ b[i % (b.empty() ? 1 : b.size())]));
  }
  return diff == 0 && !b.empty();
}

std::string_view as_view(boost::beast::string_view s) { return {s.data(), s.size()}; }

Response unauthorized(const Request& req, std::string_view detail) {
  Response res = problem(401, detail, {}, req.version(), req.keep_alive());
  res.set(bhttp::field::www_authenticate, "Bearer realm=\"pingpong\"");
  return res;
}

// nullopt when the request may go on; else the 401 / 403 answer.
std::optional<Response> check_token(const Request& req, const AppContext& ctx) {
  const auto it = req.find(bhttp::field::authorization);
  if (it == req.end()) {
    return unauthorized(req, "this request changes data: it needs \"Authorization: Bearer "
                             "<coach token>\"");
  }
  const std::string_view value = as_view(it->value());
  constexpr std::string_view kScheme = "Bearer ";
  if (value.size() <= kScheme.size() ||
      !std::equal(kScheme.begin(), kScheme.end(), value.begin(),
                  [](char x, char y) { return std::tolower(x) == std::tolower(y); })) {
    return unauthorized(req, "the Authorization header must be \"Bearer <coach token>\"");
  }
  std::string_view token = value.substr(kScheme.size());
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
  if (!same_token(token, ctx.coach_token)) {
    return problem(403, "the coach token is wrong", {}, req.version(), req.keep_alive());
  }
  return std::nullopt;
}

Response api_route(const Request& req, const AppContext& ctx, std::string_view path,
                   std::string_view query) {
  const auto segments = split_path(path);
  std::string allow;
  for (const Route& r : routes()) {
    std::map<std::string, std::string> params;
    if (!match(r.pattern, segments, &params)) continue;
    if (r.method != req.method()) {
      const auto name = bhttp::to_string(r.method);
      if (allow.find(as_view(name)) == std::string::npos) {
        allow += (allow.empty() ? "" : ", ") + std::string(as_view(name));
      }
      continue;
    }
    if (r.write) {
      if (auto refused = check_token(req, ctx)) return std::move(*refused);
    }
    try {
      Call call{req, ctx, std::move(params), parse_query(query)};
      Reply reply = r.handler(call);
      Response res = json_response(req, reply.status, reply.body);
      if (!reply.location.empty()) res.set(bhttp::field::location, reply.location);
      return res;
    } catch (const api::FieldError& e) {
      return problem(400, e.reason(), e.field(), req.version(), req.keep_alive());
    } catch (const strategies::ParamError& e) {
      return problem(400, e.reason(), e.field(), req.version(), req.keep_alive());
    } catch (const api::ApiError& e) {
      if (e.status() >= 500) spdlog::error("{} {}: {}", as_view(req.method_string()), path, e.what());
      return problem(e.status(), e.what(), e.field(), req.version(), req.keep_alive(), e.title());
    } catch (const std::exception& e) {
      spdlog::error("{} {}: internal error: {}", as_view(req.method_string()), path, e.what());
      return problem(500, "internal error (logged by the server)", {}, req.version(),
                     req.keep_alive());
    }
  }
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
  res.body() = api::dump17(body);
  res.prepare_payload();
  return res;
}

Response handle(const Request& req, const AppContext& ctx) {
  try {
    const std::string_view target = as_view(req.target());
    const auto q = target.find('?');
    const std::string_view path = target.substr(0, q);
    const std::string_view query =
        q == std::string_view::npos ? std::string_view{} : target.substr(q + 1);
    if (path == "/api" || path.starts_with("/api/")) {
      try {
        return api_route(req, ctx, path, query);
      } catch (const api::FieldError& e) {  // a malformed query string
        return problem(400, e.reason(), e.field(), req.version(), req.keep_alive());
      }
    }
    if (path == "/ws") {
      Response res = problem(426, "/ws is the WebSocket: send an upgrade request", {},
                             req.version(), req.keep_alive());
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
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return problem(500, "internal error (logged by the server)", {}, req.version(), false);
  }
}

}  // namespace pingpong::http
