// The WebSocket's messages (docs/api.md, "WebSocket /ws"; issue 10): the client's decoded (the
// JSON text of a frame → its type, match, token and payload) and the server's error frame. Pure:
// it checks the shapes only; server/service/ws_conversation compares the token, decides who is
// coach and acts. FieldErrors name the member ("message", "type", "match", "token", "payload",
// or an unknown member); the payloads of set_objectives / set_strategy are the match service's
// to decode.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "server/api/json_util.hpp"

namespace pingpong::api {

enum class ClientMessageType { kSubscribe, kUnsubscribe, kSetObjectives, kSetStrategy };

// "subscribe", "unsubscribe", "set_objectives", "set_strategy".
std::string_view type_name(ClientMessageType type);
// set_objectives and set_strategy need the coach token.
bool is_coach_command(ClientMessageType type);

// "match": an integer id ≥ 1, or "all" where allowed (subscribe, unsubscribe).
struct MatchRef {
  bool all = false;
  std::int64_t id = 0;  // ≥ 1 unless `all`
};
// "all" or the id, as the replies name the match.
api::json encode_match_ref(const MatchRef& ref);

// The first step: the frame's JSON object and its type. FieldError "message" (not JSON, not an
// object) or "type" (missing, not a string, unknown).
struct ClientFrame {
  ClientMessageType type = ClientMessageType::kSubscribe;
  api::json message;  // the whole object
};
ClientFrame read_client_frame(std::string_view text);

struct ClientMessage {
  ClientMessageType type = ClientMessageType::kSubscribe;
  MatchRef match;
  std::optional<std::string> token;  // subscribe only
  api::json payload;                 // set_objectives / set_strategy only: as sent
};

// The second step: the members of the frame's type. subscribe: {"type", "match" (id or "all"),
// "token"?: string}; unsubscribe: {"type", "match" (id or "all"), …}; set_objectives /
// set_strategy: {"type", "match" (id), "payload"}. FieldError "match", "token", "payload", or an
// unknown member's name (every type refuses members it does not know, as the AsyncAPI
// document's additionalProperties: false says).
ClientMessage decode_client_frame(ClientFrame frame);

// Both steps.
ClientMessage decode_client_message(std::string_view text);

// {"type": "error", "payload": {"status", "title", "detail", "field" (null when empty)}}.
api::json encode_error_frame(int status, const std::string& title, const std::string& detail,
                             const std::string& field);

}  // namespace pingpong::api
