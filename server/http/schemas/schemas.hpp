// The JSON Schemas of every object the server takes or sends, in one table: the components of
// the OpenAPI document (openapi.cpp) and of the AsyncAPI document (asyncapi.cpp) are both this
// table, so a Match, an Objective or a Problem is described once for REST and the WebSocket.
//
// Each area's schemas are JSON text (schemas/*.cpp). Where a member takes the values of one of
// the code's own tables, the text says `"enum": "@name"` (or `"@name?"`: the values and null)
// and the table (schema_enums.cpp) supplies them, so the document names exactly what the
// server's decoders accept and its encoders write.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "server/api/json_util.hpp"

namespace pingpong::http {

// Every component schema, enums filled in ("#/components/schemas/<name>" refers to them).
const api::json& component_schemas();

// The values of the code's table `name` ("quantity", "strategy", "miss", …); throws
// std::out_of_range naming an unknown table.
std::vector<std::string> enum_table(std::string_view name);

// `schema` with every "enum": "@name" replaced by the table's values (schemas.cpp).
api::json with_enums(api::json schema);

// `base` (an object schema) with more `members` (name → schema), all of them required: a
// MatchDetail from a Match, a MatchStrike from a Strike, without allOf (so both stay closed).
api::json extended(const api::json& base, const api::json& members, const std::string& description);

// One WebSocket message of the AsyncAPI document: its "type", its component schema, what it is
// and which way it goes.
struct WsMessageDoc {
  std::string type;
  std::string schema;
  std::string summary;
  bool from_client = false;
};
// Every message of /ws: the client's, the server's replies, then one per api::kEventTypes.
const std::vector<WsMessageDoc>& ws_messages();
// The component of the event `type`'s envelope ("ball_incoming" → "BallIncomingEvent").
std::string event_schema_name(std::string_view type);

namespace schemas {
// Each area adds its schemas to `out` (one file each).
void add_common(api::json& out);    // Problem, Health, vectors, balls, objectives, strategies
void add_robot(api::json& out);     // robots, sensing and cameras
void add_compute(api::json& out);   // plan and simulate
void add_match(api::json& out);     // match requests, matches, rallies, strikes, stats
void add_training(api::json& out);  // drills, training sessions and their balls
void add_events(api::json& out);    // the WebSocket's messages and match events
}  // namespace schemas

}  // namespace pingpong::http
