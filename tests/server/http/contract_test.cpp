// The contract cannot drift (issue 18): every route of routes.cpp is an OpenAPI operation and
// every operation a route; every component schema is complete (an object schema names its
// properties and says whether others are allowed, or is a deliberate map; every array its items;
// every "required" member is a property; every $ref resolves; no "@table" enum is left); the
// request bodies are closed as their decoders are; the enums are the code's own tables; the
// AsyncAPI document has a message for every client message type and every match event, each
// naming its own "type". (The responses themselves are validated against the documents by a
// JSON Schema validator in the browser tests: tests/e2e/contract.mjs.)
#include <algorithm>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/planner/strike.hpp"
#include "server/api/event_api.hpp"
#include "server/api/json_util.hpp"
#include "server/http/router.hpp"
#include "server/http/schemas/schemas.hpp"
#include "server/api/ws_messages.hpp"
#include "strategies/registry.hpp"

namespace pingpong::testing {
namespace {

using json = api::json;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool has_type(const json& schema, const std::string& type) {
  if (!schema.contains("type")) return false;
  const json& t = schema["type"];
  if (t.is_string()) return t == type;
  return std::find(t.begin(), t.end(), json(type)) != t.end();
}

// The problems of one schema and every schema inside it (`where` names it as a JSON pointer).
void check_schema(const json& schema, const std::string& where, const json& components,
                  std::vector<std::string>* problems) {
  auto problem = [&](const std::string& what) { problems->push_back(where + ": " + what); };
  if (!schema.is_object()) {
    problem("not a schema object");
    return;
  }
  if (schema.contains("$ref")) {
    const std::string ref = schema["$ref"];
    const std::string prefix = "#/components/schemas/";
    if (ref.rfind(prefix, 0) != 0 || !components.contains(ref.substr(prefix.size()))) {
      problem("$ref " + ref + " names no component");
    }
  }
  // The AsyncAPI document's payloads are read as AsyncAPI schemas (a superset of draft-07), the
  // OpenAPI document's as 2020-12: the table keeps to the keywords both mean alike.
  for (const char* key : {"prefixItems", "$defs", "unevaluatedProperties", "unevaluatedItems",
                          "dependentRequired", "dependentSchemas", "$anchor", "$dynamicRef"}) {
    if (schema.contains(key)) problem(std::string("uses ") + key + ", which draft-07 lacks");
  }
  if (schema.contains("enum") && !schema["enum"].is_array()) {
    problem("enum is not a list (an unresolved table?): " + schema["enum"].dump());
  }
  if (schema.contains("enum") && schema["enum"].is_array()) {
    if (schema["enum"].empty()) problem("an empty enum");
    for (const json& v : schema["enum"]) {
      if (v == "?" || v == "") problem("enum value " + v.dump() + " (a to_string fallback)");
    }
  }
  if (has_type(schema, "object")) {
    // A map: its members' schema; or deliberately open: additionalProperties true.
    const bool map = schema.contains("additionalProperties") &&
                     (schema["additionalProperties"].is_object() ||
                      schema["additionalProperties"] == json(true));
    if (!schema.contains("properties") && !map) {
      problem("an object without properties (and not a map with additionalProperties)");
    }
    if (schema.contains("properties") && !schema.contains("additionalProperties")) {
      problem("says nothing of other members (additionalProperties)");
    }
  }
  if (has_type(schema, "array") && !schema.contains("items")) problem("an array without items");
  // (A "required" alone, as in then / else or beside an allOf, constrains the properties of the
  // schema it is applied with.)
  if (schema.contains("required") && schema.contains("properties")) {
    for (const json& name : schema["required"]) {
      if (!schema["properties"].contains(name)) {
        problem("requires " + name.dump() + ", which is not among its properties");
      }
    }
  }
  for (const char* key : {"properties", "$defs"}) {
    if (!schema.contains(key)) continue;
    for (const auto& [name, sub] : schema[key].items()) {
      check_schema(sub, where + "/" + key + "/" + name, components, problems);
    }
  }
  for (const char* key : {"items", "additionalProperties", "if", "then", "else", "not"}) {
    if (schema.contains(key) && schema[key].is_object()) {
      check_schema(schema[key], where + "/" + key, components, problems);
    }
  }
  for (const char* key : {"oneOf", "anyOf", "allOf"}) {
    if (!schema.contains(key)) continue;
    for (std::size_t i = 0; i < schema[key].size(); ++i) {
      check_schema(schema[key][i], where + "/" + key + "/" + std::to_string(i), components,
                   problems);
    }
  }
}

std::vector<std::string> problems_of(const json& components) {
  std::vector<std::string> problems;
  for (const auto& [name, schema] : components.items()) {
    check_schema(schema, "#/components/schemas/" + name, components, &problems);
  }
  return problems;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// Every "$ref" string anywhere in `doc`, with where it is.
void collect_refs(const json& node, const std::string& where,
                  std::vector<std::pair<std::string, std::string>>* out) {
  if (node.is_object()) {
    for (const auto& [key, value] : node.items()) {
      if (key == "$ref" && value.is_string()) {
        out->emplace_back(where, value.get<std::string>());
      } else {
        collect_refs(value, where + "/" + key, out);
      }
    }
  } else if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      collect_refs(node[i], where + "/" + std::to_string(i), out);
    }
  }
}

// A JSON pointer "#/a/b" into `doc`: does it name something?
bool resolves(const json& doc, const std::string& ref) {
  if (ref.rfind("#/", 0) != 0) return false;
  try {
    return !doc.at(json::json_pointer(ref.substr(1))).is_null();
  } catch (const std::exception&) {
    return false;
  }
}

TEST(Contract, EveryRouteIsAnOperationAndEveryOperationARoute) {
  const json& doc = http::openapi_document();
  std::set<std::string> routes, operations;
  for (const auto& r : http::routes()) {
    routes.insert(lower(std::string(http::bhttp::to_string(r.method))) + " " + r.pattern);
  }
  for (const auto& [path, ops] : doc["paths"].items()) {
    for (const auto& [method, op] : ops.items()) operations.insert(method + " " + path);
  }
  EXPECT_EQ(routes, operations);
  EXPECT_TRUE(routes.contains("get /api/asyncapi.json"));
}

TEST(Contract, EveryComponentSchemaIsComplete) {
  const json& components = http::openapi_document()["components"]["schemas"];
  ASSERT_GT(components.size(), 60u);
  const auto problems = problems_of(components);
  EXPECT_TRUE(problems.empty()) << joined(problems);
}

// The completeness check is not vacuous: it finds a bare object, an object silent on other
// members, a required member that is not a property, an array without items, a dangling $ref
// and an unresolved enum table.
TEST(Contract, TheCompletenessCheckFindsIncompleteSchemas) {
  const json broken = json::parse(R"({
    "Bare": {"type": "object"},
    "Silent": {"type": "object", "properties": {"a": {"type": "number"}}},
    "Requires": {"type": "object", "additionalProperties": false, "required": ["b"],
      "properties": {"a": {"type": "number"}}},
    "List": {"type": "array"},
    "Dangling": {"$ref": "#/components/schemas/Nowhere"},
    "Table": {"type": "string", "enum": "@quantity"},
    "Deep": {"type": "object", "additionalProperties": false,
      "properties": {"inner": {"type": ["object", "null"]}}},
    "Map": {"type": "object", "additionalProperties": {"type": "number"}},
    "Modern": {"type": "array", "prefixItems": [{"type": "number"}], "items": false}
  })");
  const auto problems = problems_of(broken);
  std::set<std::string> where;
  for (const auto& p : problems) where.insert(p.substr(0, p.find(':')));
  EXPECT_EQ(where, (std::set<std::string>{"#/components/schemas/Bare",
                                          "#/components/schemas/Silent",
                                          "#/components/schemas/Requires",
                                          "#/components/schemas/List",
                                          "#/components/schemas/Dangling",
                                          "#/components/schemas/Table",
                                          "#/components/schemas/Modern",
                                          "#/components/schemas/Deep/properties/inner"}))
      << joined(problems);
}

TEST(Contract, EveryRefOfBothDocumentsResolves) {
  for (const json* doc : {&http::openapi_document(), &http::asyncapi_document()}) {
    std::vector<std::pair<std::string, std::string>> refs;
    collect_refs(*doc, "#", &refs);
    EXPECT_GT(refs.size(), 100u);
    for (const auto& [where, ref] : refs) EXPECT_TRUE(resolves(*doc, ref)) << where << ": " << ref;
  }
}

// Every decoder of a request body reads it with ObjectReader::finish(), which refuses unknown
// members: so every request schema says so.
TEST(Contract, RequestBodiesAreClosedAsTheirDecodersAre) {
  const json& doc = http::openapi_document();
  const json& components = doc["components"]["schemas"];
  int bodies = 0;
  for (const auto& r : http::routes()) {
    if (r.doc.request_schema.empty()) continue;
    ++bodies;
    ASSERT_TRUE(components.contains(r.doc.request_schema)) << r.doc.request_schema;
    EXPECT_EQ(components[r.doc.request_schema].value("additionalProperties", json(true)),
              json(false))
        << r.doc.request_schema;
  }
  EXPECT_GE(bodies, 6);
  for (const char* name : {"BallState", "Objective", "PlannerOptions", "RacketState",
                           "RobotDescription", "RobotAxis", "CameraRequest", "OpponentProfile",
                           "ShotType", "Drill", "DrillBall", "WorldParams", "TableContact",
                           "SubscribeMessage", "UnsubscribeMessage", "SetObjectivesMessage",
                           "SetStrategyMessage", "StrategyChange"}) {
    EXPECT_EQ(components[name].value("additionalProperties", json(true)), json(false)) << name;
  }
}

TEST(Contract, EnumsAreTheCodesOwnTables) {
  const json& s = http::openapi_document()["components"]["schemas"];
  json strategies = json::array();
  for (const auto& n : strategies::Registry::global().names()) strategies.push_back(n);
  EXPECT_EQ(s["MatchRequest"]["properties"]["strategy"]["enum"], strategies);
  EXPECT_GE(strategies.size(), 3u);
  const json& quantities = s["Objective"]["properties"]["quantity"]["enum"];
  EXPECT_EQ(quantities.size(), static_cast<std::size_t>(planner::kLastQuantity) + 1);
  for (const json& q : quantities) {
    planner::Quantity parsed;
    EXPECT_TRUE(planner::parse_quantity(q.get<std::string>(), &parsed)) << q;
  }
  EXPECT_EQ(s["Strike"]["properties"]["miss"]["enum"],
            json({"no_meeting", "bounced_first", "off_racket", "not_approaching", nullptr}));
  EXPECT_EQ(s["Match"]["properties"]["status"]["enum"],
            json({"running", "finished", "stopped", "aborted"}));
  EXPECT_EQ(s["Sensing"]["enum"], json({"camera", "state"}));
  EXPECT_EQ(s["Rally"]["properties"]["reason"]["enum"].size(), 10u);
  EXPECT_THROW(http::enum_table("no_such_table"), std::out_of_range);
}

TEST(Contract, TheAsyncApiDocumentHasEveryMessage) {
  const json& doc = http::asyncapi_document();
  EXPECT_EQ(doc["asyncapi"], "3.0.0");
  EXPECT_EQ(doc["channels"]["ws"]["address"], "/ws");
  EXPECT_EQ(doc["components"]["schemas"], http::openapi_document()["components"]["schemas"]);
  std::set<std::string> expected = {"subscribed", "unsubscribed", "ack", "error"};
  for (const auto t : api::kEventTypes) expected.insert(std::string(t));
  for (int t = 0; t <= static_cast<int>(api::ClientMessageType::kSetStrategy); ++t) {
    expected.insert(std::string(api::type_name(static_cast<api::ClientMessageType>(t))));
  }
  std::set<std::string> documented;
  const json& schemas = doc["components"]["schemas"];
  for (const auto& [name, message] : doc["components"]["messages"].items()) {
    documented.insert(name);
    const std::string ref = message["payload"]["$ref"];
    const json& schema = schemas[ref.substr(ref.rfind('/') + 1)];
    EXPECT_EQ(schema["properties"]["type"]["const"], name) << ref;
    EXPECT_TRUE(std::find(schema["required"].begin(), schema["required"].end(), json("type")) !=
                schema["required"].end())
        << ref;
  }
  EXPECT_EQ(documented, expected);
  // Each operation's messages are the channel's, and every message goes one way or the other.
  std::set<std::string> routed;
  for (const auto& [name, op] : doc["operations"].items()) {
    for (const json& m : op["messages"]) {
      const std::string ref = m["$ref"];
      EXPECT_EQ(ref.rfind("#/channels/ws/messages/", 0), 0u) << ref;
      routed.insert(ref.substr(ref.rfind('/') + 1));
    }
  }
  EXPECT_EQ(routed, expected);
  // A match event carries seq; match_over may come without it (a stored match).
  EXPECT_EQ(schemas["PointEvent"]["required"], json({"type", "match", "seq", "payload"}));
  EXPECT_EQ(schemas["MatchOverEvent"]["required"], json({"type", "match", "payload"}));
}

}  // namespace
}  // namespace pingpong::testing
