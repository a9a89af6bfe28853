// The OpenAPI 3.1 document: paths from the route table (router.hpp), so the two cannot
// disagree; the components are the schema table (schemas/schemas.hpp), shared with the AsyncAPI
// document of the WebSocket.
#include <string>

#include "server/http/problem.hpp"
#include "server/http/router.hpp"
#include "server/http/schemas/schemas.hpp"

namespace pingpong::http {

namespace {

using api::json;

json problem_response(int status) {
  json r;
  r["description"] = std::string(status_title(status));
  r["content"]["application/problem+json"]["schema"]["$ref"] = "#/components/schemas/Problem";
  return r;
}

json with_retry_after(json response) {
  response["headers"]["Retry-After"] = {
      {"description", "whole seconds to wait before trying again"},
      {"schema", {{"type", "integer"}, {"minimum", 1}}}};
  return response;
}

// The settings' conditional requests (issue 18, preconditions.hpp).
json precondition_parameter(bhttp::verb method) {
  if (method == bhttp::verb::get) {
    return {{"name", "If-None-Match"},
            {"in", "header"},
            {"required", false},
            {"description",
             "entity tags (or *): 304 without a body when the current ETag is "
             "among them"},
            {"schema", {{"type", "string"}}}};
  }
  return {{"name", "If-Match"},
          {"in", "header"},
          {"required", false},
          {"description",
           "optional precondition: the ETag of the settings as last read (a list, "
           "or *); 412 when they have changed since. Without it the change is "
           "made unconditionally"},
          {"schema", {{"type", "string"}}}};
}

void add_etag_responses(bhttp::verb method, json& responses) {
  json& ok = responses["200"];
  ok["headers"]["ETag"] = {{"description", "strong entity tag of the settings returned"},
                           {"schema", {{"type", "string"}}}};
  if (method == bhttp::verb::get) {
    responses["304"] = {{"description", "Not Modified (If-None-Match names the current ETag)"},
                        {"headers", {{"ETag", ok["headers"]["ETag"]}}}};
    return;
  }
  json failed = problem_response(412);
  failed["description"] =
      "Precondition Failed: the settings changed since the If-Match ETag was read; the "
      "problem's \"etag\" member and the ETag header give the current one";
  failed["headers"]["ETag"] = {{"description", "the current entity tag"},
                               {"schema", {{"type", "string"}}}};
  responses["412"] = std::move(failed);
}

json build_document() {
  json doc;
  doc["openapi"] = "3.1.0";
  doc["info"] = {{"title", "pingpong"},
                 {"version", "0.1.0"},
                 {"description", "The pingpong server's REST API (docs/api.md). Errors are "
                                 "application/problem+json (RFC 9457)."}};
  doc["paths"] = json::object();
  for (const Route& r : routes()) {
    json op;
    op["operationId"] = r.doc.operation_id;
    op["summary"] = r.doc.summary;
    json params = json::array();
    for (std::size_t pos = r.pattern.find('{'); pos != std::string::npos;
         pos = r.pattern.find('{', pos + 1)) {
      const auto end = r.pattern.find('}', pos);
      const std::string name = r.pattern.substr(pos + 1, end - pos - 1);
      params.push_back({{"name", name},
                        {"in", "path"},
                        {"required", true},
                        {"schema", name == "id" ? json{{"type", "integer"}, {"minimum", 1}}
                                                : json{{"type", "string"}}}});
    }
    for (const QueryDoc& q : r.doc.query) {
      params.push_back({{"name", q.name},
                        {"in", "query"},
                        {"required", false},
                        {"description", q.description},
                        {"schema", with_enums(json::parse(q.schema))}});
    }
    if (r.doc.etag) params.push_back(precondition_parameter(r.method));
    if (!params.empty()) op["parameters"] = std::move(params);
    if (!r.doc.request_schema.empty()) {
      op["requestBody"]["required"] = true;
      op["requestBody"]["content"]["application/json"]["schema"]["$ref"] =
          "#/components/schemas/" + r.doc.request_schema;
    }
    json responses;
    json ok;
    ok["description"] = r.doc.success_status == 201 ? "Created" : "OK";
    ok["content"]["application/json"]["schema"]["$ref"] =
        "#/components/schemas/" + r.doc.response_schema;
    if (r.doc.success_status == 201) {
      ok["headers"]["Location"]["schema"]["type"] = "string";
    }
    if (!r.doc.csv.empty()) {  // Accept: text/csv or ?format=csv
      ok["description"] =
          "OK: JSON, or with Accept: text/csv (or ?format=csv) a CSV (RFC 4180) of " + r.doc.csv;
      ok["content"]["text/csv"]["schema"] = {{"type", "string"}};
      ok["headers"]["Content-Disposition"] = {
          {"description", "with CSV: attachment; filename=\"…csv\""},
          {"schema", {{"type", "string"}}}};
      responses["406"] = problem_response(406);
      responses["406"]["description"] = "Not Acceptable: Accept allows neither JSON nor CSV";
    }
    responses[std::to_string(r.doc.success_status)] = std::move(ok);
    // Every route refuses a query parameter it does not know (allow_query) with a 400.
    responses["400"] = problem_response(400);
    if (r.write) {
      responses["401"] = problem_response(401);
      responses["403"] = problem_response(403);
      op["security"] = json::array({{{"coachToken", json::array()}}});
    }
    if (r.compute) {  // without the coach token: the budget and the rate limit (docs/api.md)
      responses["403"] = problem_response(403);
      responses["403"]["description"] = "Over the budget without the coach token";
      responses["429"] = with_retry_after(problem_response(429));
    }
    if (r.doc.operation_id == "startMatch" || r.doc.operation_id == "startTrainingSession") {
      responses["503"] = with_retry_after(problem_response(503));
    }
    if (r.pattern.find('{') != std::string::npos) responses["404"] = problem_response(404);
    if (r.doc.operation_id == "stopMatch") responses["409"] = problem_response(409);
    if (!r.doc.request_schema.empty()) responses["413"] = problem_response(413);
    if (r.doc.etag) add_etag_responses(r.method, responses);
    responses["default"] = problem_response(500);
    op["responses"] = std::move(responses);
    std::string method(bhttp::to_string(r.method));
    for (char& c : method) c = static_cast<char>(c - 'A' + 'a');
    doc["paths"][r.pattern][method] = std::move(op);
  }
  doc["components"]["schemas"] = component_schemas();
  doc["components"]["securitySchemes"]["coachToken"] = {
      {"type", "http"}, {"scheme", "bearer"},
      {"description", "the coach token printed by `pingpong serve` (or --coach-token)"}};
  return doc;
}

}  // namespace

const api::json& openapi_document() {
  static const api::json doc = build_document();
  return doc;
}

}  // namespace pingpong::http
