// The REST router: a pure function from a request (and the AppContext) to a response. One
// route table names every endpoint; the OpenAPI document (openapi.cpp) is built from it too.
//
// Order of the checks: a CORS preflight (cors.hpp), the route (404), the method (405 with Allow;
// HEAD is a GET without its body), the coach token for writes (401 / 403), the rate limit for
// the compute routes (429 with Retry-After, rate_limit.hpp), then the handler; whatever a
// handler throws becomes problem+json: FieldError and ParamError 400 naming the field,
// ApiError its status (a BudgetError with its "limit" and "requested"), anything else 500
// (logged). Every 503 gets a Retry-After; with CORS on, every answer its CORS headers.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/api/json_util.hpp"
#include "server/app/context.hpp"
#include "server/http/types.hpp"

namespace pingpong::http {

// What a handler gets: the request, the context, the {name} segments of the path and the
// decoded query string.
struct Call {
  const Request& req;
  const AppContext& ctx;
  std::map<std::string, std::string> path;
  std::map<std::string, std::string> query;
  bool coach = false;  // the request carries the right coach token (write or not)

  // The body as JSON (FieldError "request" when it is not JSON; an empty body is an error).
  api::json body() const;
  // Rejects any query parameter not in `allowed` (FieldError naming it).
  void allow_query(std::initializer_list<std::string_view> allowed) const;
};

// A handler's answer: a JSON body with a status (and a Location for 201); or, with a
// content_type (the CSV exports), `text` sent as it is, with Content-Disposition `disposition`
// when set. With an `etag` (the settings' GETs and PUTs, preconditions.hpp) the answer carries
// it as its ETag, and a GET whose If-None-Match names it is answered 304 without a body.
struct Reply {
  int status = 200;
  api::json body;
  std::string location;
  std::string content_type{};
  std::string text{};
  std::string disposition{};
  std::string etag{};  // (an initializer: the handlers that set none need not name it)
};

using Handler = std::function<Reply(const Call&)>;

// For the OpenAPI document.
struct QueryDoc {
  std::string name;
  std::string schema;  // a JSON Schema, as JSON text ("enum": "@table" as in schemas/schemas.hpp)
  std::string description;
};

struct RouteDoc {
  std::string operation_id;
  std::string summary;
  std::string request_schema;   // a component of #/components/schemas, or empty: no body
  std::string response_schema;  // idem, for the success answer
  int success_status = 200;
  std::vector<QueryDoc> query;
  // Non-empty: the route also answers text/csv (Accept or ?format=csv; 406 for neither), and
  // this says what the CSV holds.
  std::string csv{};
  // The answer carries an ETag (the settings, issue 18): a GET takes If-None-Match (304), a PUT
  // If-Match (412).
  bool etag = false;
};

struct Route {
  bhttp::verb method;
  std::string pattern;  // "/api/matches/{id}": a {name} segment matches any one segment
  bool write = false;   // needs the coach token
  Handler handler;
  RouteDoc doc;
  // CPU-bound and open to anyone (plan, simulate): rate-limited per client unless the request
  // carries the coach token. (Matches and training need the token, so they are not limited;
  // their services bound their queues instead: 503 with Retry-After.)
  bool compute = false;
};

// The route table (routes.cpp), in the order of docs/api.md.
const std::vector<Route>& routes();

// The OpenAPI 3.1 document of routes() (openapi.cpp).
const api::json& openapi_document();
// The AsyncAPI 3.0 document of the WebSocket /ws (asyncapi.cpp); the same component schemas.
const api::json& asyncapi_document();

// Splits a target into its path and decoded query ("a=1&b=x%20y"); FieldError for a malformed
// escape in the query.
std::map<std::string, std::string> parse_query(std::string_view query);

// Who sent a request, as the rate limit sees it.
struct ClientInfo {
  std::string key = "unknown";  // client_key() of the remote address (rate_limit.hpp)
  bool admitted = false;        // admit() has already taken its token: do not take another
};

// Seconds a 503's Retry-After asks a client to wait (a full queue, a shutdown).
inline constexpr int kRetryAfterUnavailable = 5;

// The whole HTTP side of one request: /api/… through the route table, anything else a static
// file of ctx.web_root. Never throws.
Response handle(const Request& req, const AppContext& ctx, const ClientInfo& client = {});

// The rate limit alone, for a session that hands compute requests to another thread: nullopt
// when the request may go on (not a compute route, the coach token, a token left in the
// client's bucket: taken), else the whole 429 answer. Then handle() with `admitted` set.
std::optional<Response> admit(const Request& req, const AppContext& ctx,
                              const ClientInfo& client);

// A 503 problem with Retry-After: `retry_after` (and the CORS headers), for the session's own
// refusals (a full plan pool).
Response unavailable(const Request& req, const AppContext& ctx, std::string_view detail,
                     int retry_after);

// The methods `path` answers ("POST, GET, HEAD"; HEAD after every GET), empty for an /api path
// that names no route; "GET, HEAD" for the static files.
std::string allowed_methods(std::string_view path);

// A JSON answer (application/json, doubles in their shortest round-trip form).
Response json_response(const Request& req, int status, const api::json& body);

}  // namespace pingpong::http
