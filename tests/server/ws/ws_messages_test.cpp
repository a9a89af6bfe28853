// The WebSocket client messages' decoder (server/api/ws_messages.hpp): shapes only, no session.
#include "server/api/ws_messages.hpp"

#include <gtest/gtest.h>

#include <string>
#include <string_view>

namespace pingpong {
namespace {

using api::json;
using api::ClientMessage;
using api::ClientMessageType;

ClientMessage decode(const json& message) { return api::decode_client_message(message.dump()); }

// The text is refused with a FieldError naming `field`, with the reason `reason` when given.
void expect_text_error(std::string_view text, const std::string& field,
                       const std::string& reason = {}) {
  SCOPED_TRACE(std::string(text));
  try {
    api::decode_client_message(text);
    ADD_FAILURE() << "no error";
  } catch (const api::FieldError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_FALSE(e.reason().empty());
    if (!reason.empty()) {
      EXPECT_EQ(e.reason(), reason);
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FieldError: " << e.what();
  }
}
void expect_error(const json& message, const std::string& field, const std::string& reason = {}) {
  expect_text_error(message.dump(), field, reason);
}

TEST(WsProtocolTest, SubscribeDecodes) {
  auto m = decode({{"type", "subscribe"}, {"match", 12}});
  EXPECT_EQ(m.type, ClientMessageType::kSubscribe);
  EXPECT_FALSE(m.match.all);
  EXPECT_EQ(m.match.id, 12);
  EXPECT_FALSE(m.token);
  EXPECT_TRUE(m.payload.is_null());

  m = decode({{"type", "subscribe"}, {"match", "all"}, {"token", "s3cret"}});
  EXPECT_TRUE(m.match.all);
  ASSERT_TRUE(m.token);
  EXPECT_EQ(*m.token, "s3cret");
  EXPECT_EQ(api::encode_match_ref(m.match), "all");
  EXPECT_EQ(api::encode_match_ref({false, 7}), 7);
}

TEST(WsProtocolTest, UnsubscribeDecodesAndRefusesOtherMembers) {
  auto m = decode({{"type", "unsubscribe"}, {"match", "all"}});
  EXPECT_EQ(m.type, ClientMessageType::kUnsubscribe);
  EXPECT_TRUE(m.match.all);
  m = decode({{"type", "unsubscribe"}, {"match", 3}});
  EXPECT_EQ(m.match.id, 3);
  EXPECT_FALSE(m.token);
  // Like every other message (until 2026-12-13 unsubscribe ignored them).
  expect_error({{"type", "unsubscribe"}, {"match", 3}, {"token", "t"}}, "token", "unknown member");
  expect_error({{"type", "unsubscribe"}, {"match", 3}, {"extra", true}}, "extra", "unknown member");
  expect_error({{"type", "unsubscribe"}, {"match", 3}, {"", true}}, "message",
               "has a member with an empty name");
}

TEST(WsProtocolTest, CoachCommandsDecodeWithTheirPayloadAsSent) {
  const json objectives{
      {"objectives", json::array({json{{"quantity", "spin"}, {"goal", "max"}, {"weight", 0.2}}})}};
  auto m = decode({{"type", "set_objectives"}, {"match", 4}, {"payload", objectives}});
  EXPECT_EQ(m.type, ClientMessageType::kSetObjectives);
  EXPECT_EQ(m.match.id, 4);
  EXPECT_EQ(m.payload, objectives);
  m = decode({{"type", "set_strategy"}, {"match", 4}, {"payload", "not checked here"}});
  EXPECT_EQ(m.type, ClientMessageType::kSetStrategy);
  EXPECT_EQ(m.payload, "not checked here") << "the payload is the match service's to decode";
  EXPECT_TRUE(api::is_coach_command(ClientMessageType::kSetObjectives));
  EXPECT_TRUE(api::is_coach_command(ClientMessageType::kSetStrategy));
  EXPECT_FALSE(api::is_coach_command(ClientMessageType::kSubscribe));
  EXPECT_FALSE(api::is_coach_command(ClientMessageType::kUnsubscribe));
  EXPECT_EQ(api::type_name(ClientMessageType::kSetStrategy), "set_strategy");
}

TEST(WsProtocolTest, TheFrameStepGivesTheTypeBeforeTheMembersAreChecked) {
  // The session refuses a coach command without the token (401) before looking at its members.
  const auto frame = api::read_client_frame(R"({"type": "set_strategy", "match": "all"})");
  EXPECT_EQ(frame.type, ClientMessageType::kSetStrategy);
  EXPECT_THROW(api::decode_client_frame(frame), api::FieldError);
}

TEST(WsProtocolTest, BadTextOrEnvelope) {
  expect_text_error("{not json", "message");
  expect_text_error("", "message");
  expect_text_error("[1, 2]", "message", "must be a JSON object");
  expect_text_error("\"subscribe\"", "message", "must be a JSON object");
  expect_error(json{{"match", 1}}, "type", "is required: a string");
  expect_error(json{{"type", 3}, {"match", 1}}, "type", "is required: a string");
  expect_error(json{{"type", "dance"}}, "type",
               "must be subscribe, unsubscribe, set_objectives or set_strategy, got \"dance\"");
}

TEST(WsProtocolTest, BadMatchRefs) {
  const std::string with_all = "must be a match id (an integer ≥ 1) or \"all\"";
  const std::string id_only = "must be a match id (an integer ≥ 1)";
  expect_error(json{{"type", "subscribe"}}, "match", "is required");
  expect_error(json{{"type", "subscribe"}, {"match", "some"}}, "match", with_all);
  expect_error(json{{"type", "subscribe"}, {"match", -3}}, "match", with_all);
  expect_error(json{{"type", "subscribe"}, {"match", 0}}, "match", with_all);
  expect_error(json{{"type", "subscribe"}, {"match", 1.5}}, "match", with_all);
  expect_error(json{{"type", "unsubscribe"}, {"match", nullptr}}, "match", with_all);
  expect_text_error(R"({"type": "unsubscribe", "match": 18446744073709551615})", "match", with_all);
  expect_error(json{{"type", "set_objectives"}, {"match", "all"}, {"payload", json::object()}},
               "match", id_only);
  expect_error(json{{"type", "set_strategy"}, {"payload", json::object()}}, "match", "is required");
}

TEST(WsProtocolTest, BadMembers) {
  expect_error(json{{"type", "subscribe"}, {"match", 1}, {"token", 5}}, "token",
               "must be a string");
  expect_error(json{{"type", "subscribe"}, {"match", "all"}, {"colour", 1}}, "colour",
               "unknown member");
  expect_error(json{{"type", "set_objectives"}, {"match", 1}}, "payload", "is required");
  expect_error(json{{"type", "set_strategy"}, {"match", 1}, {"payload", {}}, {"token", "t"}},
               "token", "unknown member");
  expect_error(json{{"type", "subscribe"}, {"match", 1}, {"", 1}}, "message",
               "has a member with an empty name");
  // The match is checked before the payload, the payload before unknown members.
  expect_error(json{{"type", "set_strategy"}, {"match", 0}, {"colour", 1}}, "match");
  expect_error(json{{"type", "set_strategy"}, {"match", 1}, {"colour", 1}}, "payload");
}

}  // namespace
}  // namespace pingpong
