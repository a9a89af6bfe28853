// The WebSocket /ws sessions, in process, with real Beast clients over loopback. The server side
// is ws::WsListener (read the upgrade request, hand the connection to ws::run_session), so these
// tests exercise the WebSocket half alone; tests/server/http covers the HTTP listener's upgrade.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <atomic>
#include <iostream>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "server/api/history_api.hpp"
#include "server/api/json_util.hpp"
#include "server/app/context.hpp"
#include "server/service/match_service.hpp"
#include "server/service/settings.hpp"
#include "server/store/store.hpp"
#include "server/hub/hub.hpp"
#include "server/ws/ws_listener.hpp"
#include "tests/server/auth/bearer_cases.hpp"

namespace pingpong {
namespace {

namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using api::json;
using namespace std::chrono_literals;

// A blocking client with a receive timeout (a hung test fails instead of hanging).
class Client {
 public:
  // `authorization`, when given, is the upgrade's Authorization value as it stands.
  Client(unsigned short port, const std::string& bearer = {}, int receive_buffer = 0,
         const std::string& authorization = {})
      : ws_(ioc_) {
    auto& sock = ws_.next_layer();
    sock.open(tcp::v4());
    if (receive_buffer > 0) {
      ::setsockopt(sock.native_handle(), SOL_SOCKET, SO_RCVBUF, &receive_buffer,
                   sizeof receive_buffer);
    }
    sock.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    const std::string value =
        authorization.empty() && !bearer.empty() ? "Bearer " + bearer : authorization;
    if (!value.empty()) {
      ws_.set_option(websocket::stream_base::decorator(
          [value](websocket::request_type& req) { req.set(bhttp::field::authorization, value); }));
    }
    ws_.handshake("127.0.0.1", "/ws");
    ws_.text(true);
  }
  void send(const json& message) { ws_.write(net::buffer(message.dump())); }
  void send_text(const std::string& text) { ws_.write(net::buffer(text)); }
  void send_binary(const std::string& bytes) {
    ws_.binary(true);
    ws_.write(net::buffer(bytes));
    ws_.text(true);
  }
  // The next message, or nullopt on close / error / nothing within `limit` (error() says which:
  // timed_out). An asynchronous read run for a bounded time: a blocking socket's SO_RCVTIMEO
  // does not end Asio's blocking reads (they poll again), so a hung server would hang the test.
  std::optional<json> read(std::chrono::steady_clock::duration limit = 30s) {
    beast::flat_buffer buffer;
    bool done = false;
    ws_.async_read(buffer, [&](beast::error_code ec, std::size_t) {
      ec_ = ec;
      done = true;
    });
    ioc_.restart();
    ioc_.run_for(limit);
    if (!done) {
      beast::error_code ignored;
      ws_.next_layer().cancel(ignored);
      ioc_.restart();
      ioc_.run();
      ec_ = net::error::timed_out;
      return std::nullopt;
    }
    if (ec_) return std::nullopt;
    return json::parse(beast::buffers_to_string(buffer.data()));
  }
  // Reads until `pred` holds for a message (returned) or the connection ends (nullopt).
  std::optional<json> read_until(const std::function<bool(const json&)>& pred,
                                 std::vector<json>* seen = nullptr) {
    for (;;) {
      auto m = read();
      if (!m) return std::nullopt;
      if (seen) seen->push_back(*m);
      if (pred(*m)) return m;
    }
  }
  beast::error_code error() const { return ec_; }
  websocket::close_reason close_reason() const { return ws_.reason(); }

 private:
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
  beast::error_code ec_;
};

bool is(const json& m, const std::string& type) { return m.at("type") == type; }

class WsTest : public ::testing::Test {
 protected:
  void start_server(ServerLimits limits = {}, double time_scale = 1.0) {
    std::random_device rd;
    dir_ = std::filesystem::temp_directory_path() /
           ("pingpong_ws_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(dir_);
    store_ = store::Store::open(dir_ / "test.db");
    settings_ = std::make_unique<service::Settings>(store_.get());
    service::MatchServiceOptions o;
    o.workers = 2;
    o.time_scale = time_scale;
    matches_ = std::make_unique<service::MatchService>(*store_, *settings_, &hub_, o);
    ctx_.store = store_.get();
    ctx_.settings = settings_.get();
    ctx_.matches = matches_.get();
    ctx_.hub = &hub_;
    ctx_.coach_token = "s3cret-token";
    ctx_.limits = limits;
    acceptor_ = std::make_shared<ws::WsListener>(
        ioc_, ctx_, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
    acceptor_->run();
    work_.emplace(net::make_work_guard(ioc_));
    for (int i = 0; i < 2; ++i) threads_.emplace_back([this] { ioc_.run(); });
  }
  void TearDown() override {
    if (matches_) matches_->stop_all_and_wait();
    if (acceptor_) acceptor_->stop();
    work_.reset();
    ioc_.stop();
    for (auto& t : threads_) t.join();
    matches_.reset();
    settings_.reset();
    store_.reset();
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }
  unsigned short port() const { return acceptor_->port(); }
  std::int64_t start_match(json request) {
    return matches_->start(request).at("id").get<std::int64_t>();
  }
  // Waits (polling) until `pred` holds, at most `timeout`.
  static bool eventually(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (pred()) return true;
      std::this_thread::sleep_for(10ms);
    }
    return pred();
  }

  std::filesystem::path dir_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<service::Settings> settings_;
  hub::Hub hub_;
  std::unique_ptr<service::MatchService> matches_;
  AppContext ctx_;
  net::io_context ioc_{2};
  std::optional<net::executor_work_guard<net::io_context::executor_type>> work_;
  std::shared_ptr<ws::WsListener> acceptor_;
  std::vector<std::thread> threads_;
};

// The events of one match, checked: seq 0.. without gaps, match_started first, match_over last.
void expect_whole_match(const std::vector<json>& messages, std::int64_t id) {
  std::vector<json> events;
  for (const auto& m : messages) {
    if (m.contains("match") && m.at("match") == id && m.contains("seq")) events.push_back(m);
  }
  ASSERT_GE(events.size(), 3u);
  for (std::size_t i = 0; i < events.size(); ++i) {
    ASSERT_EQ(events[i].at("seq").get<std::uint64_t>(), i) << "a gap before " << events[i].at("type");
  }
  EXPECT_EQ(events.front().at("type"), "match_started");
  EXPECT_EQ(events.back().at("type"), "match_over");
  EXPECT_EQ(events.back().at("payload").at("status"), "finished");
}

TEST_F(WsTest, WatchAMatchFromStartToMatchOver) {
  start_server();
  Client c(port());
  c.send({{"type", "subscribe"}, {"match", "all"}});
  auto sub = c.read();
  ASSERT_TRUE(sub);
  EXPECT_EQ(*sub, (json{{"type", "subscribed"}, {"payload", {{"match", "all"}, {"coach", false}}}}));
  EXPECT_TRUE(eventually([&] { return hub_.all_subscribers() == 1; }, 2s));
  const auto id = start_match({{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 1},
                               {"seed", 3}});
  std::vector<json> seen;
  auto over = c.read_until([&](const json& m) { return is(m, "match_over") && m.at("match") == id; },
                           &seen);
  ASSERT_TRUE(over) << c.error().message();
  expect_whole_match(seen, id);
  EXPECT_EQ(over->at("payload").at("id"), id);
  std::set<std::string> types;
  for (const auto& m : seen) types.insert(m.at("type").get<std::string>());
  for (const char* t : {"match_started", "rally_started", "ball_incoming", "strike_planned",
                        "strike_executed", "ball_landed", "point", "game_over", "match_over"}) {
    EXPECT_TRUE(types.count(t)) << t;
  }
}

TEST_F(WsTest, SubscribeToOneRunningMatchAndToAFinishedOne) {
  start_server({}, 0.05);  // realtime, paced at 1/20 of the ball's time
  const auto id = start_match({{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 1},
                               {"seed", 6}, {"pace", "realtime"}});
  const auto other = start_match({{"strategy", "random"}, {"opponent", "beginner"},
                                  {"best_of", 1}, {"seed", 7}});
  Client c(port());
  c.send({{"type", "subscribe"}, {"match", id}});
  auto sub = c.read();
  ASSERT_TRUE(sub);
  EXPECT_EQ(sub->at("payload").at("match"), id);
  std::vector<json> seen;
  auto over = c.read_until([&](const json& m) { return is(m, "match_over"); }, &seen);
  ASSERT_TRUE(over);
  EXPECT_EQ(over->at("match"), id);
  std::uint64_t prev = 0;
  bool first = true;
  for (const auto& m : seen) {
    EXPECT_EQ(m.at("match"), id) << "only the subscribed match";
    if (!first) {
      EXPECT_EQ(m.at("seq").get<std::uint64_t>(), prev + 1);
    }
    prev = m.at("seq").get<std::uint64_t>();
    first = false;
  }
  matches_->wait_idle();
  // A finished match answers with its stored summary as one match_over.
  Client d(port());
  d.send({{"type", "subscribe"}, {"match", other}});
  auto s2 = d.read();
  ASSERT_TRUE(s2);
  EXPECT_EQ(s2->at("type"), "subscribed");
  auto stored = d.read();
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->at("type"), "match_over");
  EXPECT_EQ(stored->at("match"), other);
  EXPECT_EQ(stored->at("payload").at("status"), "finished");
  EXPECT_EQ(stored->at("payload"), [&] {
    json m = api::match_json(*store_, other);
    m.erase("games_detail");
    return m;
  }());
}

// However close to a match's end a client subscribes, it gets exactly one match_over: from the
// hub if it subscribed in time, else the stored Match. (Before the hub remembered ended matches,
// a subscription just as the match ended could get both.) The subscriptions are spread over the
// match's length and past its end; a duplicate would arrive before the unsubscribe's answer,
// since the hub's delivery is queued on the session's strand before its subscribe handler ends.
TEST_F(WsTest, SubscribingAsAMatchEndsGivesExactlyOneMatchOver) {
  start_server();
  const json request = {{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 1}};
  auto t0 = std::chrono::steady_clock::now();
  const auto with_seed = [&](int seed) {
    json r = request;
    r["seed"] = seed;
    return r;
  };
  start_match(with_seed(100));
  matches_->wait_idle();
  const auto length = std::chrono::steady_clock::now() - t0;
  Client c(port());
  constexpr int kTrials = 24;
  for (int k = 0; k < kTrials; ++k) {
    const auto id = start_match(with_seed(101 + k));
    // From half the match's length to a quarter past its end.
    std::this_thread::sleep_for(length / 2 + length * k * 3 / (4 * kTrials));
    c.send({{"type", "subscribe"}, {"match", id}});
    int overs = 0;
    const auto count = [&](const json& m) {
      if (is(m, "match_over") && m.at("match") == id) ++overs;
    };
    ASSERT_TRUE(c.read_until([&](const json& m) { count(m); return is(m, "subscribed"); }))
        << c.error().message();
    if (overs == 0) {
      ASSERT_TRUE(c.read_until([&](const json& m) { count(m); return overs > 0; }))
          << c.error().message();
    }
    matches_->wait_idle();
    c.send({{"type", "unsubscribe"}, {"match", id}});
    ASSERT_TRUE(c.read_until([&](const json& m) { count(m); return is(m, "unsubscribed"); }));
    EXPECT_EQ(overs, 1) << "trial " << k << ", match " << id;
  }
}

TEST_F(WsTest, SlowClientIsDroppedWhileAFastOneReceivesEverything) {
  ServerLimits limits;
  limits.ws_queue_messages = 128;
  limits.ws_queue_bytes = 256 * 1024;
  start_server(limits);
  Client slow(port(), {}, 4096);  // a small receive window, and it never reads after subscribing
  slow.send({{"type", "subscribe"}, {"match", "all"}});
  ASSERT_TRUE(slow.read());
  Client fast(port());
  fast.send({{"type", "subscribe"}, {"match", "all"}});
  ASSERT_TRUE(fast.read());
  ASSERT_TRUE(eventually([&] { return hub_.all_subscribers() == 2; }, 2s));
  const auto id = start_match({{"strategy", "corner"}, {"opponent", "intermediate"},
                               {"best_of", 5}, {"seed", 21}});
  const auto id2 = start_match({{"strategy", "random"}, {"opponent", "advanced"},
                                {"best_of", 5}, {"seed", 22}});
  std::vector<json> seen;
  int overs = 0;
  ASSERT_TRUE(fast.read_until([&](const json& m) { return is(m, "match_over") && ++overs == 2; },
                              &seen))
      << fast.error().message() << " after " << seen.size() << " messages";
  expect_whole_match(seen, id);
  expect_whole_match(seen, id2);
  std::size_t bytes = 0;
  for (const auto& m : seen) bytes += m.dump().size();
  std::cerr << "fast got " << seen.size() << " messages, " << bytes << " bytes\n";
  // The slow one was dropped (its subscription gone, its session closed by the server) ...
  EXPECT_TRUE(eventually([&] { return hub_.all_subscribers() == 1; }, 5s));
  EXPECT_TRUE(eventually([&] { return hub_.sessions() == 1; }, 5s));
  // ... and what it can still read ends before match_over, with close 1008 or a cut connection.
  std::size_t got = 0;
  bool saw_over = false;
  while (auto m = slow.read()) {
    ++got;
    saw_over = saw_over || is(*m, "match_over");
  }
  EXPECT_FALSE(saw_over);
  EXPECT_LT(got, seen.size());
  if (slow.error() == websocket::error::closed) {
    EXPECT_EQ(slow.close_reason().code, websocket::close_code::policy_error);
  }
}

// The upgrade's Authorization is judged by auth::check_bearer, as the REST router judges it
// (the same cases in tests/server/http/etag_http_test.cpp).
TEST_F(WsTest, TheUpgradesBearerTokenIsCheckedAsRestChecksIt) {
  start_server();
  for (const auto& c : pingpong::testing::bearer_cases("s3cret-token")) {
    Client client(port(), {}, 0, c.authorization);
    client.send({{"type", "subscribe"}, {"match", "all"}});
    const auto sub = client.read_until([](const json& m) { return is(m, "subscribed"); });
    ASSERT_TRUE(sub) << c.authorization;
    EXPECT_EQ(sub->at("payload").at("coach"), c.coach) << c.authorization;
  }
}

TEST_F(WsTest, CoachCommandsNeedTheToken) {
  start_server({}, 0.05);
  const auto id = start_match({{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 3},
                               {"seed", 12}, {"pace", "realtime"}});
  const json set_objectives{
      {"type", "set_objectives"},
      {"match", id},
      {"payload",
       {{"objectives", json::array({json{{"quantity", "spin"}, {"goal", "max"}, {"weight", 0.2}}})}}}};
  // Without a token: 401, and the connection stays usable.
  Client watcher(port());
  watcher.send(set_objectives);
  auto e = watcher.read();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->at("type"), "error");
  EXPECT_EQ(e->at("payload").at("status"), 401);
  // A wrong token in subscribe: 403, not a coach.
  watcher.send({{"type", "subscribe"}, {"match", id}, {"token", "wrong"}});
  e = watcher.read();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->at("payload").at("status"), 403);
  EXPECT_EQ(e->at("payload").at("field"), "token");

  // The token in subscribe: coach.
  Client coach(port());
  coach.send({{"type", "subscribe"}, {"match", id}, {"token", "s3cret-token"}});
  auto sub = coach.read_until([](const json& m) { return is(m, "subscribed"); });
  ASSERT_TRUE(sub);
  EXPECT_EQ(sub->at("payload").at("coach"), true);
  coach.send(set_objectives);
  auto ack = coach.read_until([](const json& m) { return is(m, "ack") || is(m, "error"); });
  ASSERT_TRUE(ack);
  ASSERT_EQ(ack->at("type"), "ack") << ack->dump();
  EXPECT_EQ(ack->at("payload").at("request"), "set_objectives");
  EXPECT_EQ(ack->at("payload").at("match"), id);
  const int from = ack->at("payload").at("from_rally").get<int>();
  auto changed = coach.read_until([](const json& m) {
    return is(m, "objectives_changed") || is(m, "match_over");
  });
  ASSERT_TRUE(changed);
  ASSERT_EQ(changed->at("type"), "objectives_changed");
  EXPECT_EQ(changed->at("payload").at("from_rally"), from);

  // The token in the upgrade request's Authorization header: coach too.
  Client header_coach(port(), "s3cret-token");
  header_coach.send({{"type", "subscribe"}, {"match", id}});
  sub = header_coach.read_until([](const json& m) { return is(m, "subscribed"); });
  ASSERT_TRUE(sub);
  EXPECT_EQ(sub->at("payload").at("coach"), true);
  header_coach.send({{"type", "set_strategy"}, {"match", id}, {"payload", {{"strategy", "spin-heavy"}}}});
  ack = header_coach.read_until([](const json& m) { return is(m, "ack") || is(m, "error"); });
  ASSERT_TRUE(ack);
  ASSERT_EQ(ack->at("type"), "ack") << ack->dump();
  EXPECT_EQ(ack->at("payload").at("request"), "set_strategy");
  auto strategy_changed = header_coach.read_until([](const json& m) {
    return is(m, "strategy_changed") || is(m, "match_over");
  });
  ASSERT_TRUE(strategy_changed);
  EXPECT_EQ(strategy_changed->at("type"), "strategy_changed");
  EXPECT_EQ(strategy_changed->at("payload").at("strategy"), "spin-heavy");
  EXPECT_EQ(strategy_changed->at("payload").at("from_rally"),
            ack->at("payload").at("from_rally"));
}

TEST_F(WsTest, BadMessagesAreAnsweredWithErrorsAndTheConnectionStays) {
  start_server();
  Client c(port(), "s3cret-token");
  auto expect_error = [&](const std::function<void()>& send, int status, const json& field) {
    send();
    auto e = c.read();
    ASSERT_TRUE(e) << c.error().message();
    ASSERT_EQ(e->at("type"), "error") << e->dump();
    EXPECT_EQ(e->at("payload").at("status"), status) << e->dump();
    EXPECT_EQ(e->at("payload").at("field"), field) << e->dump();
    EXPECT_FALSE(e->at("payload").at("detail").get<std::string>().empty());
    EXPECT_FALSE(e->at("payload").at("title").get<std::string>().empty());
  };
  expect_error([&] { c.send_text("{not json"); }, 400, "message");
  expect_error([&] { c.send_text("[1, 2]"); }, 400, "message");
  expect_error([&] { c.send({{"match", 1}}); }, 400, "type");
  expect_error([&] { c.send({{"type", "dance"}}); }, 400, "type");
  expect_error([&] { c.send({{"type", "subscribe"}}); }, 400, "match");
  expect_error([&] { c.send({{"type", "subscribe"}, {"match", "some"}}); }, 400, "match");
  expect_error([&] { c.send({{"type", "subscribe"}, {"match", -3}}); }, 400, "match");
  expect_error([&] { c.send({{"type", "subscribe"}, {"match", 9999}}); }, 404, nullptr);
  expect_error([&] { c.send({{"type", "subscribe"}, {"match", "all"}, {"colour", 1}}); }, 400,
               "colour");
  expect_error([&] { c.send({{"type", "set_objectives"}, {"match", 9999}, {"payload",
                                                                          {{"objectives", json::array()}}}}); },
               404, nullptr);
  expect_error([&] { c.send({{"type", "set_objectives"}, {"match", 1}}); }, 400, "payload");
  expect_error([&] {
    c.send({{"type", "set_objectives"}, {"match", 1},
            {"payload", {{"objectives", json::array({json{{"quantity", "spin"}, {"weight", -1}}})}}}});
  }, 400, "payload.objectives[0].weight");
  expect_error([&] { c.send_binary("\x01\x02"); }, 400, nullptr);
  // A finished match refuses coach commands: 409.
  const auto id = start_match({{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 1},
                               {"seed", 2}});
  matches_->wait_idle();
  expect_error([&] { c.send({{"type", "set_strategy"}, {"match", id}, {"payload",
                                                                      {{"strategy", "corner"}}}}); },
               409, nullptr);
  // Still connected and serving.
  c.send({{"type", "subscribe"}, {"match", "all"}});
  auto sub = c.read();
  ASSERT_TRUE(sub);
  EXPECT_EQ(sub->at("type"), "subscribed");
  EXPECT_EQ(sub->at("payload").at("coach"), true);
  c.send({{"type", "unsubscribe"}, {"match", "all"}});
  auto unsub = c.read();
  ASSERT_TRUE(unsub);
  EXPECT_EQ(unsub->at("type"), "unsubscribed");
  EXPECT_TRUE(eventually([&] { return hub_.all_subscribers() == 0; }, 2s));
}

TEST_F(WsTest, OversizedMessageClosesWith1009) {
  ServerLimits limits;
  limits.ws_message_bytes = 1024;
  start_server(limits);
  Client c(port());
  c.send_text(std::string(4096, ' '));
  EXPECT_FALSE(c.read());
  // The server's close frame (1009) was read (answering it may find the socket already shut,
  // so the read's own error varies: closed, broken pipe, not connected).
  EXPECT_TRUE(c.error()) << "the connection ended";
  EXPECT_EQ(c.close_reason().code, websocket::close_code::too_big);
}

}  // namespace
}  // namespace pingpong
