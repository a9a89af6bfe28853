// The WebSocket client's conversation without a socket (issue 18: the session only moves bytes,
// the logic is here): its answers to each frame, the coach's token from the upgrade or from
// subscribe, and the subscriptions it makes in the hub (a message published to a subscribed
// match reaches the subscriber; after unsubscribe it does not). ws_test checks the same through
// real connections.
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/api/json_util.hpp"
#include "server/app/context.hpp"
#include "server/hub/hub.hpp"
#include "server/service/ws_conversation.hpp"

namespace pingpong {
namespace {

using api::json;
using service::WsConversation;

class Inbox : public hub::Subscriber {
 public:
  void deliver(std::int64_t match_id, const hub::Message& message) override {
    got.push_back(std::to_string(match_id) + " " + *message);
  }
  std::vector<std::string> got;
};

class WsConversationTest : public ::testing::Test {
 protected:
  WsConversationTest() {
    ctx_.hub = &hub_;
    ctx_.coach_token = "s3cret";
  }
  json one(WsConversation& c, const std::string& text) {
    const auto answers = c.handle(text, inbox_);
    EXPECT_EQ(answers.size(), 1u) << text;
    return answers.empty() ? json() : answers.front();
  }
  hub::Hub hub_;
  AppContext ctx_;
  std::shared_ptr<Inbox> inbox_ = std::make_shared<Inbox>();
};

TEST_F(WsConversationTest, SubscribeThenUnsubscribeWiresTheHub) {
  WsConversation c(ctx_, false);
  const json subscribed = one(c, R"({"type": "subscribe", "match": 7})");
  EXPECT_EQ(subscribed, json::parse(R"({"type": "subscribed",
                                        "payload": {"match": 7, "coach": false}})"));
  EXPECT_EQ(hub_.subscribers(7), 1u);
  hub_.publish(7, std::make_shared<const std::string>("e0"));
  hub_.publish(8, std::make_shared<const std::string>("other"));
  EXPECT_EQ(inbox_->got, std::vector<std::string>{"7 e0"});
  EXPECT_EQ(one(c, R"({"type": "unsubscribe", "match": 7})")["type"], "unsubscribed");
  EXPECT_EQ(hub_.subscribers(7), 0u);
  hub_.publish(7, std::make_shared<const std::string>("e1"));
  EXPECT_EQ(inbox_->got.size(), 1u);

  EXPECT_EQ(one(c, R"({"type": "subscribe", "match": "all"})")["payload"]["match"], "all");
  EXPECT_EQ(hub_.all_subscribers(), 1u);
  EXPECT_EQ(one(c, R"({"type": "unsubscribe", "match": "all"})")["payload"]["match"], "all");
  EXPECT_EQ(hub_.all_subscribers(), 0u);
}

TEST_F(WsConversationTest, CoachCommandsNeedTheTokenFromTheUpgradeOrFromSubscribe) {
  WsConversation stranger(ctx_, false);
  const json refused = one(stranger, R"({"type": "set_objectives", "match": 1, "payload": {}})");
  EXPECT_EQ(refused["type"], "error");
  EXPECT_EQ(refused["payload"]["status"], 401);
  EXPECT_FALSE(stranger.coach());

  const json wrong = one(stranger, R"({"type": "subscribe", "match": "all", "token": "guess"})");
  EXPECT_EQ(wrong["payload"]["status"], 403);
  EXPECT_EQ(wrong["payload"]["field"], "token");
  EXPECT_EQ(hub_.all_subscribers(), 0u) << "a refused subscription is not made";

  const json right = one(stranger, R"({"type": "subscribe", "match": "all", "token": "s3cret"})");
  EXPECT_EQ(right["payload"]["coach"], true);
  EXPECT_TRUE(stranger.coach());
  // The coach now passes the token check; with no match service here it is a 503, not a 401.
  EXPECT_EQ(one(stranger, R"({"type": "set_strategy", "match": 1, "payload": {}})")["payload"]
                ["status"],
            503);

  WsConversation upgraded(ctx_, service::coach_by_authorization("Bearer s3cret", "s3cret"));
  EXPECT_TRUE(upgraded.coach());
  EXPECT_FALSE(service::coach_by_authorization("", "s3cret"));
  EXPECT_FALSE(service::coach_by_authorization("Bearer guess", "s3cret"));
}

TEST_F(WsConversationTest, BadFramesAnswerOneErrorNamingTheMember) {
  WsConversation c(ctx_, false);
  EXPECT_EQ(one(c, "not json")["payload"]["field"], "message");
  EXPECT_EQ(one(c, R"({"type": "dance"})")["payload"]["field"], "type");
  EXPECT_EQ(one(c, R"({"type": "subscribe", "match": 0})")["payload"]["field"], "match");
  EXPECT_EQ(one(c, R"({"type": "subscribe", "match": 1, "colour": "red"})")["payload"]["field"],
            "colour");
  const json binary = WsConversation::binary_frame_refused();
  EXPECT_EQ(binary["type"], "error");
  EXPECT_EQ(binary["payload"]["status"], 400);
  EXPECT_TRUE(binary["payload"]["field"].is_null());
}

}  // namespace
}  // namespace pingpong
