// The hub's subscriptions and its memory of ended matches: publish_last and subscribe decide, under
// one lock, whether a subscriber gets a match's last message from the hub or must be given the
// stored match (ws_session's subscribe), so that every subscription gets exactly one match_over.
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/hub/hub.hpp"

namespace pingpong::hub {
namespace {

class Inbox : public Subscriber {
 public:
  void deliver(std::int64_t match_id, const Message& message) override {
    got.push_back(std::to_string(match_id) + ":" + *message);
  }
  std::vector<std::string> got;
};

Message text(const std::string& s) { return std::make_shared<const std::string>(s); }

TEST(Hub, ASubscriberBeforeTheLastMessageGetsItAndIsForgotten) {
  Hub hub;
  auto a = std::make_shared<Inbox>();
  EXPECT_FALSE(hub.subscribe(7, a));
  hub.publish(7, text("rally"));
  hub.publish_last(7, text("match_over"));
  EXPECT_EQ(a->got, (std::vector<std::string>{"7:rally", "7:match_over"}));
  EXPECT_EQ(hub.subscribers(7), 0u);  // the match's subscriptions ended with it
  hub.publish(7, text("late"));       // nothing more reaches it
  EXPECT_EQ(a->got.size(), 2u);
}

TEST(Hub, ASubscriberAfterTheLastMessageIsToldTheMatchEnded) {
  Hub hub;
  auto early = std::make_shared<Inbox>();
  auto late = std::make_shared<Inbox>();
  EXPECT_FALSE(hub.subscribe(3, early));
  hub.publish_last(3, text("match_over"));
  EXPECT_TRUE(hub.subscribe(3, late));  // the session sends the stored match instead
  EXPECT_EQ(hub.subscribers(3), 0u);    // and no entry is kept for it
  EXPECT_TRUE(late->got.empty());
  EXPECT_EQ(early->got, (std::vector<std::string>{"3:match_over"}));
  // Another match is unaffected; "all" subscribers get every match's last message.
  auto all = std::make_shared<Inbox>();
  hub.subscribe_all(all);
  EXPECT_FALSE(hub.subscribe(4, late));
  hub.publish_last(4, text("over4"));
  EXPECT_EQ(late->got, (std::vector<std::string>{"4:over4"}));
  EXPECT_EQ(all->got, (std::vector<std::string>{"4:over4"}));
}

TEST(Hub, RemembersTheLastEndedMatchesOnly) {
  Hub hub;
  hub.publish_last(1, text("over"));
  for (std::int64_t id = 2; id <= static_cast<std::int64_t>(Hub::kEndedKept) + 1; ++id) {
    hub.publish_last(id, text("over"));
  }
  auto s = std::make_shared<Inbox>();
  // Match 1 is forgotten (the oldest of kEndedKept + 1): the session then asks whether the match
  // is running, and it is not, so it still sends the stored match; the newest are remembered.
  EXPECT_FALSE(hub.subscribe(1, s));
  EXPECT_TRUE(hub.subscribe(2, s));
  EXPECT_TRUE(hub.subscribe(static_cast<std::int64_t>(Hub::kEndedKept) + 1, s));
}

TEST(Hub, ADestroyedSubscriberIsSkipped) {
  Hub hub;
  auto kept = std::make_shared<Inbox>();
  {
    auto gone = std::make_shared<Inbox>();
    EXPECT_FALSE(hub.subscribe(5, gone));
  }
  EXPECT_FALSE(hub.subscribe(5, kept));
  EXPECT_EQ(hub.subscribers(5), 1u);
  hub.publish(5, text("e"));
  EXPECT_EQ(kept->got, (std::vector<std::string>{"5:e"}));
}

}  // namespace
}  // namespace pingpong::hub
