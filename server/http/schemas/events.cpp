// The WebSocket /ws messages (docs/api.md, "WebSocket /ws"): the client's (server/ws/
// ws_messages.cpp decodes them; their payloads server/service), the server's replies
// (server/ws/ws_session.cpp) and the match events (server/api/event_api.cpp, the envelope with
// "seq"). The AsyncAPI document (asyncapi.cpp) names one message for each.
#include <stdexcept>

#include "server/api/event_api.hpp"
#include "server/http/schemas/schemas.hpp"

namespace pingpong::http {

namespace {

using api::json;

const char* const kMessages = R"json({
  "MatchRef": {"oneOf": [{"type": "integer", "minimum": 1}, {"type": "string", "const": "all"}],
    "description": "a match id, or \"all\" for every match"},
  "SubscribeMessage": {"type": "object", "required": ["type", "match"], "additionalProperties": false,
    "properties": {"type": {"const": "subscribe"}, "match": {"$ref": "#/components/schemas/MatchRef"},
      "token": {"type": "string", "description": "the coach token: coach commands on this connection"}}},
  "UnsubscribeMessage": {"type": "object", "required": ["type", "match"], "additionalProperties": false,
    "properties": {"type": {"const": "unsubscribe"}, "match": {"$ref": "#/components/schemas/MatchRef"}}},
  "SetObjectivesMessage": {"type": "object", "required": ["type", "match", "payload"], "additionalProperties": false,
    "description": "coach only: the objective terms from the next rally on",
    "properties": {"type": {"const": "set_objectives"}, "match": {"type": "integer", "minimum": 1},
      "payload": {"$ref": "#/components/schemas/ObjectivesRequest"}}},
  "StrategyChange": {"type": "object", "required": ["strategy"], "additionalProperties": false,
    "properties": {"strategy": {"type": "string", "enum": "@strategy"},
      "params": {"$ref": "#/components/schemas/StrategyParams", "description": "default: the strategy's stored config"}}},
  "SetStrategyMessage": {"type": "object", "required": ["type", "match", "payload"], "additionalProperties": false,
    "description": "coach only: the strategy from the next rally on",
    "properties": {"type": {"const": "set_strategy"}, "match": {"type": "integer", "minimum": 1},
      "payload": {"$ref": "#/components/schemas/StrategyChange"}}},
  "SubscribedMessage": {"type": "object", "required": ["type", "payload"], "additionalProperties": false,
    "properties": {"type": {"const": "subscribed"}, "payload": {"type": "object", "required": ["match", "coach"],
      "additionalProperties": false, "properties": {"match": {"$ref": "#/components/schemas/MatchRef"},
        "coach": {"type": "boolean", "description": "the connection may send coach commands"}}}}},
  "UnsubscribedMessage": {"type": "object", "required": ["type", "payload"], "additionalProperties": false,
    "properties": {"type": {"const": "unsubscribed"}, "payload": {"type": "object", "required": ["match"],
      "additionalProperties": false, "properties": {"match": {"$ref": "#/components/schemas/MatchRef"}}}}},
  "AckMessage": {"type": "object", "required": ["type", "payload"], "additionalProperties": false,
    "properties": {"type": {"const": "ack"}, "payload": {"type": "object",
      "required": ["request", "match", "from_rally"], "additionalProperties": false,
      "properties": {"request": {"type": "string", "enum": "@coach_command"},
        "match": {"type": "integer", "minimum": 1},
        "from_rally": {"type": "integer", "minimum": 0, "description": "applied from this rally, the next to start"}}}}},
  "ErrorMessage": {"type": "object", "required": ["type", "payload"], "additionalProperties": false,
    "properties": {"type": {"const": "error"}, "payload": {"type": "object",
      "required": ["status", "title", "detail", "field"], "additionalProperties": false,
      "properties": {"status": {"type": "integer", "minimum": 400, "maximum": 599}, "title": {"type": "string"},
        "detail": {"type": "string"},
        "field": {"type": ["string", "null"], "description": "the member at fault (\"payload.objectives[0].weight\"), null when none is"}}}}},
  "RallyStarted": {"type": "object", "required": ["rally", "server", "score", "games"], "additionalProperties": false,
    "properties": {"rally": {"type": "integer", "minimum": 0}, "server": {"type": "string", "enum": "@player"},
      "score": {"$ref": "#/components/schemas/Score", "description": "before the rally"},
      "games": {"$ref": "#/components/schemas/Score"}}},
  "BallIncoming": {"type": "object", "additionalProperties": false,
    "required": ["rally", "strike", "serve", "lead_time", "times", "positions", "truth", "observed",
      "observed_bounce_time", "frames", "track"],
    "description": "the ball coming to the robot, sent once the robot's turn is played; frames and track are [] in state sensing and for the robot's toss",
    "properties": {"rally": {"type": "integer", "minimum": 0}, "strike": {"type": "integer", "minimum": 0},
      "serve": {"type": "boolean"}, "lead_time": {"type": "number"},
      "times": {"type": "array", "items": {"type": "number"}},
      "positions": {"type": "array", "items": {"$ref": "#/components/schemas/Vec3"}},
      "truth": {"$ref": "#/components/schemas/BallState"},
      "observed": {"$ref": "#/components/schemas/BallState", "description": "the robot's estimate just after the bounce"},
      "observed_bounce_time": {"type": ["number", "null"], "description": "[s], the bounce as the robot estimated it"},
      "frames": {"type": "array", "items": {"$ref": "#/components/schemas/Frame"}},
      "track": {"type": "array", "items": {"$ref": "#/components/schemas/TrackPoint"}}}},
  "StrikePlanned": {"type": "object", "additionalProperties": false,
    "required": ["rally", "strike", "serve", "target", "objectives", "feasible", "reason", "time",
      "racket_velocity", "racket_angles", "racket_normal", "contact_point", "predicted_landing",
      "predicted_path", "cost", "evaluations", "plan_time", "replanned", "sensing", "frames", "plans",
      "estimate_error"],
    "properties": {"rally": {"type": "integer", "minimum": 0}, "strike": {"type": "integer", "minimum": 0},
      "serve": {"type": "boolean"}, "target": {"$ref": "#/components/schemas/Vec2"},
      "objectives": {"type": "array", "items": {"$ref": "#/components/schemas/Objective"}},
      "feasible": {"type": "boolean"}, "reason": {"type": ["string", "null"], "description": "null when feasible"},
      "time": {"type": ["number", "null"]}, "racket_velocity": {"$ref": "#/components/schemas/NullableVec3"},
      "racket_angles": {"$ref": "#/components/schemas/NullableVec2"},
      "racket_normal": {"$ref": "#/components/schemas/NullableVec3"},
      "contact_point": {"$ref": "#/components/schemas/NullableVec3", "description": "null when infeasible"},
      "predicted_landing": {"$ref": "#/components/schemas/NullableVec2", "description": "null when infeasible"},
      "predicted_path": {"type": "array", "items": {"$ref": "#/components/schemas/Vec3"}},
      "cost": {"type": ["number", "null"], "description": "null when infinite"},
      "evaluations": {"type": "integer", "minimum": 0}, "plan_time": {"type": "number"},
      "replanned": {"type": "boolean"}, "sensing": {"type": "string", "enum": "@sensing"},
      "frames": {"type": "integer", "minimum": 0}, "plans": {"type": "integer", "minimum": 0},
      "estimate_error": {"$ref": "#/components/schemas/EstimateError"}}},
  "StrikeExecuted": {"type": "object", "additionalProperties": false,
    "required": ["rally", "strike", "hit", "miss", "contact_time", "contact_point", "racket_angles",
      "racket_normal", "landed", "hit_net", "landing", "on_opponent_half", "target", "error", "times",
      "positions"],
    "properties": {"rally": {"type": "integer", "minimum": 0}, "strike": {"type": "integer", "minimum": 0},
      "hit": {"type": "boolean"}, "miss": {"type": ["string", "null"], "enum": "@miss?", "description": "null on a hit"},
      "contact_time": {"type": ["number", "null"]},
      "contact_point": {"$ref": "#/components/schemas/NullableVec3", "description": "null on a miss"},
      "racket_angles": {"$ref": "#/components/schemas/Vec2", "description": "as executed [rad]"},
      "racket_normal": {"$ref": "#/components/schemas/Vec3"},
      "landed": {"type": "boolean"}, "hit_net": {"type": "boolean"},
      "landing": {"$ref": "#/components/schemas/NullableVec2", "description": "null unless landed"},
      "on_opponent_half": {"type": "boolean"}, "target": {"$ref": "#/components/schemas/Vec2"},
      "error": {"type": ["number", "null"], "description": "[m], null unless landed"},
      "times": {"type": "array", "items": {"type": "number"}},
      "positions": {"type": "array", "items": {"$ref": "#/components/schemas/Vec3"}}}},
  "BallLanded": {"type": "object", "required": ["rally", "struck_by", "position", "side", "on_table"],
    "additionalProperties": false,
    "properties": {"rally": {"type": "integer", "minimum": 0}, "struck_by": {"type": "string", "enum": "@player"},
      "position": {"$ref": "#/components/schemas/Vec2"}, "side": {"type": "string", "enum": "@side"},
      "on_table": {"type": "boolean"}}},
  "Point": {"type": "object", "required": ["rally", "winner", "reason", "detail", "score", "games"],
    "additionalProperties": false,
    "properties": {"rally": {"type": "integer", "minimum": 0}, "winner": {"type": "string", "enum": "@player"},
      "reason": {"type": "string", "enum": "@point_reason"}, "detail": {"type": "string"},
      "score": {"$ref": "#/components/schemas/Score"}, "games": {"$ref": "#/components/schemas/Score"}}},
  "GameOver": {"type": "object", "required": ["game", "score", "games"], "additionalProperties": false,
    "properties": {"game": {"type": "integer", "minimum": 0}, "score": {"$ref": "#/components/schemas/Score"},
      "games": {"$ref": "#/components/schemas/Score"}}},
  "ObjectivesChanged": {"type": "object", "required": ["from_rally", "objectives"], "additionalProperties": false,
    "properties": {"from_rally": {"type": "integer", "minimum": 0},
      "objectives": {"type": "array", "items": {"$ref": "#/components/schemas/Objective"}}}},
  "StrategyChanged": {"type": "object", "required": ["from_rally", "strategy", "params"], "additionalProperties": false,
    "properties": {"from_rally": {"type": "integer", "minimum": 0},
      "strategy": {"type": "string", "enum": "@strategy"},
      "params": {"$ref": "#/components/schemas/StrategyParams", "description": "every parameter"}}}
})json";

// Each event type's payload (a component) and what it says.
struct EventDoc {
  std::string_view type;
  const char* payload;
  const char* summary;
};
constexpr EventDoc kEvents[] = {
    {"match_started", "Match", "the match has started (its robot: the full description)"},
    {"rally_started", "RallyStarted", "a rally starts"},
    {"ball_incoming", "BallIncoming", "a ball comes to the robot: its flight, frames and track"},
    {"strike_planned", "StrikePlanned", "the robot's plan for a strike"},
    {"strike_executed", "StrikeExecuted", "the robot's strike as executed (not for its serve)"},
    {"ball_landed", "BallLanded", "a struck ball landed"},
    {"point", "Point", "a rally ended: who won it and why"},
    {"game_over", "GameOver", "a game ended"},
    {"objectives_changed", "ObjectivesChanged", "the coach's objectives apply from this rally"},
    {"strategy_changed", "StrategyChanged", "another strategy plays from this rally"},
    {"match_over", "Match", "the match is over: the stored Match (no seq when answering a subscription to a match that is not running)"},
};

const EventDoc& event_doc(std::string_view type) {
  for (const EventDoc& e : kEvents) {
    if (e.type == type) return e;
  }
  throw std::out_of_range("no schema for the event \"" + std::string(type) + "\"");
}

std::string camel(std::string_view snake) {
  std::string out;
  bool upper = true;
  for (const char c : snake) {
    if (c == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(c - 'a' + 'A') : c;
    upper = false;
  }
  return out;
}

}  // namespace

std::string event_schema_name(std::string_view type) { return camel(type) + "Event"; }

const std::vector<WsMessageDoc>& ws_messages() {
  static const std::vector<WsMessageDoc> all = [] {
    std::vector<WsMessageDoc> out = {
        {"subscribe", "SubscribeMessage", "watch a match (or \"all\"); a token makes the connection coach", true},
        {"unsubscribe", "UnsubscribeMessage", "stop watching a match (or \"all\")", true},
        {"set_objectives", "SetObjectivesMessage", "coach: set a running match's objectives", true},
        {"set_strategy", "SetStrategyMessage", "coach: set a running match's strategy", true},
        {"subscribed", "SubscribedMessage", "the answer to subscribe", false},
        {"unsubscribed", "UnsubscribedMessage", "the answer to unsubscribe", false},
        {"ack", "AckMessage", "a coach command is accepted", false},
        {"error", "ErrorMessage", "a message was refused; the connection stays open", false},
    };
    for (const std::string_view type : api::kEventTypes) {
      out.push_back({std::string(type), event_schema_name(type), event_doc(type).summary, false});
    }
    return out;
  }();
  return all;
}

void schemas::add_events(json& out) {
  out.update(json::parse(kMessages));
  for (const std::string_view type : api::kEventTypes) {
    const EventDoc& doc = event_doc(type);
    json envelope = {
        {"type", "object"},
        {"additionalProperties", false},
        {"description", std::string("match event ") + std::string(type) + ": " + doc.summary},
        {"required", type == "match_over" ? json{"type", "match", "payload"}
                                          : json{"type", "match", "seq", "payload"}},
        {"properties",
         {{"type", {{"const", std::string(type)}}},
          {"match", {{"type", "integer"}, {"minimum", 1}}},
          {"seq", {{"type", "integer"}, {"minimum", 0}, {"description", "from 0 per match, no gaps"}}},
          {"payload", {{"$ref", "#/components/schemas/" + std::string(doc.payload)}}}}}};
    out[event_schema_name(type)] = std::move(envelope);
  }
  // A stored match event (GET /api/matches/{id}/events): any of the envelopes above, exactly as
  // its watchers got it.
  json any = json::array();
  for (const std::string_view type : api::kEventTypes) {
    any.push_back({{"$ref", "#/components/schemas/" + event_schema_name(type)}});
  }
  out["EventEnvelope"] = {{"description", "a match event envelope as the WebSocket sent it"},
                          {"oneOf", std::move(any)}};
  out["EventList"] = json::parse(R"json({"type": "object", "required": ["events", "next_page_token"],
    "additionalProperties": false,
    "properties": {"events": {"type": "array", "items": {"$ref": "#/components/schemas/EventEnvelope"}},
      "next_page_token": {"type": ["string", "null"]}}})json");
}

}  // namespace pingpong::http
