#include "server/http/problem.hpp"

#include "server/api/json_util.hpp"

namespace pingpong::http {

std::string_view status_title(int status) {
  switch (status) {
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 406: return "Not Acceptable";
    case 408: return "Request Timeout";
    case 409: return "Conflict";
    case 412: return "Precondition Failed";
    case 413: return "Content Too Large";
    case 426: return "Upgrade Required";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    default: return "Error";
  }
}

std::string_view problem_type(int status) {
  switch (status) {
    case 400: return "/problems/bad-request";
    case 401: return "/problems/unauthorized";
    case 403: return "/problems/forbidden";
    case 404: return "/problems/not-found";
    case 405: return "/problems/method-not-allowed";
    case 406: return "/problems/not-acceptable";
    case 408: return "/problems/request-timeout";
    case 409: return "/problems/conflict";
    case 412: return "/problems/precondition-failed";
    case 413: return "/problems/body-too-large";
    case 426: return "/problems/upgrade-required";
    case 429: return "/problems/too-many-requests";
    case 431: return "/problems/headers-too-large";
    case 500: return "/problems/internal-error";
    case 503: return "/problems/unavailable";
    default: return "about:blank";
  }
}

Response problem(int status, std::string_view detail, std::string_view field, unsigned version,
                 bool keep_alive, std::string_view title) {
  return problem(status, detail, field, version, keep_alive, title, api::json::object());
}

Response problem(int status, std::string_view detail, std::string_view field, unsigned version,
                 bool keep_alive, std::string_view title, const api::json& members) {
  api::json body;
  body["type"] = problem_type(status);
  body["title"] = title.empty() ? status_title(status) : title;
  body["status"] = status;
  body["detail"] = detail;
  if (!field.empty()) body["field"] = field;
  for (const auto& [name, value] : members.items()) body[name] = value;
  Response res{static_cast<bhttp::status>(status), version};
  res.set(bhttp::field::content_type, "application/problem+json");
  res.set(bhttp::field::cache_control, "no-store");
  res.keep_alive(keep_alive);
  res.body() = api::dump_json(body);
  res.prepare_payload();
  return res;
}

}  // namespace pingpong::http
