// The AsyncAPI 3.0 document of the WebSocket /ws (docs/api.md, "WebSocket /ws"): one channel,
// what the server receives and what it sends, every message's payload a component of the same
// schema table as the OpenAPI document (schemas/schemas.hpp).
#include <string>

#include "server/http/router.hpp"
#include "server/http/schemas/schemas.hpp"

namespace pingpong::http {

namespace {

using api::json;

json build_document() {
  json doc;
  doc["asyncapi"] = "3.0.0";
  doc["info"] = {
      {"title", "pingpong /ws"},
      {"version", "0.1.0"},
      {"description",
       "The pingpong server's WebSocket (docs/api.md, \"WebSocket /ws\"): JSON text frames. A "
       "client subscribes to a match or to \"all\" and receives its events, each "
       "{\"type\", \"match\", \"seq\", \"payload\"} with seq from 0 per match without gaps; with "
       "the coach token (in subscribe or the upgrade's Authorization: Bearer) it may change a "
       "running match's objectives and strategy. A refused message is answered with an error "
       "message and the connection stays open; a message over 64 KiB closes it (1009), a "
       "client too slow to read is dropped (1008). The schemas are the REST API's "
       "(/api/openapi.json) where the objects are the same."}};
  doc["defaultContentType"] = "application/json";
  // (Built apart and put in at the end: api::json keeps its members in a vector, so a reference
  // into `doc` would not survive the members added after it.)
  json channel;
  channel["address"] = "/ws";
  channel["title"] = "The match events and the coach's commands";
  channel["bindings"]["ws"] = {{"method", "GET"}, {"bindingVersion", "0.1.0"}};
  json received = json::array();
  json sent = json::array();
  for (const WsMessageDoc& m : ws_messages()) {
    doc["components"]["messages"][m.type] = {
        {"name", m.type},
        {"title", m.type},
        {"summary", m.summary},
        {"contentType", "application/json"},
        {"payload", {{"$ref", "#/components/schemas/" + m.schema}}}};
    channel["messages"][m.type]["$ref"] = "#/components/messages/" + m.type;
    (m.from_client ? received : sent).push_back({{"$ref", "#/channels/ws/messages/" + m.type}});
  }
  doc["channels"]["ws"] = std::move(channel);
  doc["operations"]["receiveClientMessage"] = {
      {"action", "receive"},
      {"channel", {{"$ref", "#/channels/ws"}}},
      {"summary", "a client's message: subscribe, unsubscribe, or a coach command"},
      {"messages", std::move(received)}};
  doc["operations"]["sendServerMessage"] = {
      {"action", "send"},
      {"channel", {{"$ref", "#/channels/ws"}}},
      {"summary", "a reply (subscribed, unsubscribed, ack, error) or a match event"},
      {"messages", std::move(sent)}};
  doc["components"]["schemas"] = component_schemas();
  doc["components"]["securitySchemes"]["coachToken"] = {
      {"type", "http"},
      {"scheme", "bearer"},
      {"description",
       "the coach token, in the upgrade request's Authorization or the subscribe message's "
       "\"token\": needed for set_objectives and set_strategy"}};
  return doc;
}

}  // namespace

const api::json& asyncapi_document() {
  static const api::json doc = build_document();
  return doc;
}

}  // namespace pingpong::http
