#include "server/api/ws_messages.hpp"

#include <initializer_list>
#include <utility>

namespace pingpong::api {

namespace {

constexpr std::pair<ClientMessageType, std::string_view> kTypes[] = {
    {ClientMessageType::kSubscribe, "subscribe"},
    {ClientMessageType::kUnsubscribe, "unsubscribe"},
    {ClientMessageType::kSetObjectives, "set_objectives"},
    {ClientMessageType::kSetStrategy, "set_strategy"},
};

MatchRef read_match(const json& message, bool allow_all) {
  if (!message.contains("match")) throw api::FieldError("match", "is required");
  const json& m = message["match"];
  if (allow_all && m.is_string() && m.get<std::string>() == "all") return {true, 0};
  if (m.is_number_integer() && m.get<std::int64_t>() >= 1) return {false, m.get<std::int64_t>()};
  throw api::FieldError("match", allow_all ? "must be a match id (an integer ≥ 1) or \"all\""
                                           : "must be a match id (an integer ≥ 1)");
}

void reject_unknown_members(const json& message, std::initializer_list<std::string_view> known) {
  for (const auto& [key, value] : message.items()) {
    bool ok = false;
    for (const auto k : known) ok = ok || key == k;
    if (ok) continue;
    // A member named "" cannot be its own field: the message is at fault.
    if (key.empty()) throw api::FieldError("message", "has a member with an empty name");
    throw api::FieldError(key, "unknown member");
  }
}

}  // namespace

std::string_view type_name(ClientMessageType type) {
  for (const auto& [t, name] : kTypes) {
    if (t == type) return name;
  }
  return "?";
}

bool is_coach_command(ClientMessageType type) {
  return type == ClientMessageType::kSetObjectives || type == ClientMessageType::kSetStrategy;
}

json encode_match_ref(const MatchRef& ref) { return ref.all ? json("all") : json(ref.id); }

ClientFrame read_client_frame(std::string_view text) {
  ClientFrame frame;
  frame.message = api::parse_json(text, "message");
  if (!frame.message.is_object()) throw api::FieldError("message", "must be a JSON object");
  const auto it = frame.message.find("type");
  if (it == frame.message.end() || !it->is_string()) {
    throw api::FieldError("type", "is required: a string");
  }
  const std::string type = it->get<std::string>();
  for (const auto& [t, name] : kTypes) {
    if (name == type) {
      frame.type = t;
      return frame;
    }
  }
  throw api::FieldError("type", "must be subscribe, unsubscribe, set_objectives or set_strategy, "
                                "got \"" + type + "\"");
}

ClientMessage decode_client_frame(ClientFrame frame) {
  ClientMessage out;
  out.type = frame.type;
  const json& message = frame.message;
  switch (frame.type) {
    case ClientMessageType::kSubscribe:
      out.match = read_match(message, true);
      if (const auto it = message.find("token"); it != message.end()) {
        if (!it->is_string()) throw api::FieldError("token", "must be a string");
        out.token = it->get<std::string>();
      }
      reject_unknown_members(message, {"type", "match", "token"});
      break;
    case ClientMessageType::kUnsubscribe:
      out.match = read_match(message, true);
      reject_unknown_members(message, {"type", "match"});
      break;
    case ClientMessageType::kSetObjectives:
    case ClientMessageType::kSetStrategy:
      out.match = read_match(message, false);
      if (!message.contains("payload")) throw api::FieldError("payload", "is required");
      reject_unknown_members(message, {"type", "match", "payload"});
      out.payload = std::move(frame.message["payload"]);
      break;
  }
  return out;
}

ClientMessage decode_client_message(std::string_view text) {
  return decode_client_frame(read_client_frame(text));
}

json encode_error_frame(int status, const std::string& title, const std::string& detail,
                        const std::string& field) {
  return json{{"type", "error"},
              {"payload",
               {{"status", status},
                {"title", title},
                {"detail", detail},
                {"field", field.empty() ? json(nullptr) : json(field)}}}};
}

}  // namespace pingpong::api
