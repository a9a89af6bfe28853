#include "server/http/cors.hpp"

#include <algorithm>

#include "server/http/problem.hpp"

namespace pingpong::http {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

bool host_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '.' || c == '[' ||
         c == ']' || c == ':';
}

// The request's Origin when it is one of `origins` (compared without case), else nullopt.
std::optional<std::string> allowed_origin(const Request& req,
                                          const std::vector<std::string>& origins) {
  const auto it = req.find(bhttp::field::origin);
  if (it == req.end()) return std::nullopt;
  const std::string origin = lower(std::string_view(it->value().data(), it->value().size()));
  if (std::find(origins.begin(), origins.end(), origin) == origins.end()) return std::nullopt;
  return std::string(it->value().data(), it->value().size());
}

void add_vary_origin(Response& res) {
  const auto it = res.find(bhttp::field::vary);
  if (it == res.end()) {
    res.set(bhttp::field::vary, "Origin");
  } else if (lower(std::string_view(it->value().data(), it->value().size())).find("origin") ==
             std::string::npos) {
    res.set(bhttp::field::vary, std::string(it->value()) + ", Origin");
  }
}

}  // namespace

std::optional<std::string> normalize_origin(std::string_view text, std::string* why) {
  const std::string s = lower(text);
  std::string_view rest;
  if (s.starts_with("http://")) {
    rest = std::string_view(s).substr(7);
  } else if (s.starts_with("https://")) {
    rest = std::string_view(s).substr(8);
  } else {
    *why = "must start with http:// or https:// (\"*\" is not accepted: name each origin)";
    return std::nullopt;
  }
  if (rest.empty()) {
    *why = "has no host";
    return std::nullopt;
  }
  for (const char c : rest) {
    if (c == '/') {
      *why = "must be scheme://host[:port] only: no path, not even a trailing \"/\"";
      return std::nullopt;
    }
    if (!host_char(c)) {
      *why = std::string("has a character an origin cannot: '") + c + "'";
      return std::nullopt;
    }
  }
  return s;
}

bool is_preflight(const Request& req) {
  return req.method() == bhttp::verb::options && req.find(bhttp::field::origin) != req.end() &&
         req.find(bhttp::field::access_control_request_method) != req.end();
}

Response preflight(const Request& req, const std::vector<std::string>& origins,
                   std::string_view methods) {
  const auto origin = allowed_origin(req, origins);
  if (!origin) {
    const auto& value = req[bhttp::field::origin];
    Response res = problem(403,
                           "origin " + std::string(value) +
                               " is not allowed (pingpong serve --cors-origin names the "
                               "origins that are)",
                           {}, req.version(), req.keep_alive());
    add_vary_origin(res);
    return res;
  }
  if (methods.empty()) {
    Response res = problem(404, "no such endpoint", {}, req.version(), req.keep_alive());
    add_vary_origin(res);
    return res;
  }
  Response res{bhttp::status::no_content, req.version()};
  res.keep_alive(req.keep_alive());
  res.set(bhttp::field::access_control_allow_origin, *origin);
  res.set(bhttp::field::access_control_allow_methods, std::string(methods));
  res.set(bhttp::field::access_control_allow_headers,
          "Authorization, Content-Type, If-Match, If-None-Match");
  res.set(bhttp::field::access_control_max_age, std::to_string(kCorsMaxAge));
  res.set(bhttp::field::vary, "Origin");
  res.prepare_payload();
  return res;
}

void add_cors_headers(const Request& req, const std::vector<std::string>& origins, Response& res) {
  if (origins.empty()) return;
  add_vary_origin(res);
  const auto origin = allowed_origin(req, origins);
  if (!origin) return;
  res.set(bhttp::field::access_control_allow_origin, *origin);
  res.set(bhttp::field::access_control_expose_headers,
          "Location, Retry-After, WWW-Authenticate, Allow, ETag");
}

}  // namespace pingpong::http
