// What the server grants a client without the coach token (issue 19): the anonymous budget of a
// plan and a simulation (403 naming the field and the limit; the token lifts it), the rate limit
// on the compute endpoints (429 with Retry-After once the bucket is empty; a fake clock, advanced
// by the test, refills it), Retry-After on every 503, CORS (off by default; a preflight allowed
// and refused), and HEAD for every GET. Mostly the router called directly; the session's own
// part (the client's address, the plan pool, HEAD framing) through real connections.
#include <boost/asio/thread_pool.hpp>

#include <boost/asio/post.hpp>

#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "engine/planner/evaluation_bound.hpp"
#include "server/api/budget.hpp"
#include "server/http/compute_queue.hpp"
#include "server/http/cors.hpp"
#include "server/http/rate_limit.hpp"
#include "server/http/router.hpp"
#include "tests/server/http/server_fixture.hpp"

namespace pingpong::testing {
namespace {

using bhttp::verb;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const std::string kBall =
    R"("ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0], "spin": [10, 10, 10]})";

std::string plan_body(const std::string& planner, const std::string& extra = "") {
  return "{" + kBall + R"(, "target": [-0.3, 1.0], "planner": )" + planner + extra + "}";
}

std::string simulate_body(double duration) {
  return "{" + kBall + R"(, "duration": )" + std::to_string(duration) + "}";
}

http::Request request(verb method, const std::string& target, const std::string& body = {},
                      const Headers& headers = {}) {
  http::Request req{method, target, 11};
  req.set(bhttp::field::host, "127.0.0.1");
  for (const auto& [name, value] : headers) req.set(name, value);
  req.body() = body;
  if (!body.empty()) req.prepare_payload();
  return req;
}

Headers with_token() { return {{"Authorization", std::string("Bearer ") + kToken}}; }

// The problem document of a router answer, checked to be one with this status.
json problem_of(const http::Response& res, int status) {
  EXPECT_EQ(res.result_int(), static_cast<unsigned>(status)) << res.body();
  EXPECT_EQ(res[bhttp::field::content_type], "application/problem+json");
  const json p = json::parse(res.body());
  EXPECT_EQ(p.value("status", 0), status);
  EXPECT_FALSE(p.value("detail", std::string()).empty());
  return p;
}

// A clock the test moves by hand.
struct FakeClock {
  Clock::time_point now = Clock::time_point() + std::chrono::hours(1);
  http::RateLimiter::Now fn() {
    return [this] { return now; };
  }
  void advance(double seconds) {
    now += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  }
};

// The default preset's estimates (4 attempts of a 20 × 21 swarm and 3 refinements of 4
// iterations; a refinement iteration costs 2 × components + 10).
struct PlannerOptionsDefaults {
  long paper_robot = 4 * (420 + 3 * (2 + 4 * 18)) + 3;  // 2,571
  long wrist = 4 * (420 + 3 * (2 + 4 * 22)) + 3;        // 2,763
};

class Strangers : public ServerFixture {
 protected:
  http::Response call(const http::Request& req, const std::string& client = "192.0.2.1") {
    http::ClientInfo info;
    info.key = client;
    return http::handle(req, ctx_, info);
  }
  // Turns the rate limit on with `rate` per second and `burst`, on the fake clock.
  void limit(double rate, double burst, std::size_t max_clients = 10000) {
    http::RateLimit l;
    l.rate = rate;
    l.burst = burst;
    l.max_clients = max_clients;
    limiter_ = std::make_unique<http::RateLimiter>(l, clock_.fn());
    ctx_.rate_limiter = limiter_.get();
  }
  void TearDown() override {
    ctx_.rate_limiter = nullptr;
    ctx_.compute_queue = nullptr;
    ServerFixture::TearDown();
  }

  FakeClock clock_;
  std::unique_ptr<http::RateLimiter> limiter_;
};

// ---------------------------------------------------------------- the anonymous budget

TEST_F(Strangers, APlanOverTheBudgetIs403NamingTheFieldAndTheLimit) {
  ASSERT_EQ(ctx_.anonymous.max_evaluations, 200000);
  // 1000 × (300 + 1) = 301,000 > 200,000: the swarm is what to lower (back to the paper's 10:
  // 3,010), more than the iterations (back to 20: 21,000).
  const std::string wide = plan_body(R"({"preset": "paper", "swarm": 1000, "iterations": 300})");
  json p = problem_of(call(request(verb::post, "/api/plan", wide)), 403);
  EXPECT_EQ(p["type"], "/problems/over-budget");
  EXPECT_EQ(p["field"], "planner.swarm");
  EXPECT_EQ(p["limit"], 200000);
  EXPECT_EQ(p["requested"], 301000);
  const std::string detail = p["detail"];
  EXPECT_NE(detail.find("200000"), std::string::npos) << detail;
  EXPECT_NE(detail.find("planner.swarm"), std::string::npos) << detail;
  EXPECT_NE(detail.find("coach token"), std::string::npos) << detail;

  // 100 × (5000 + 1): the iterations.
  p = problem_of(
      call(request(verb::post, "/api/plan",
                   plan_body(R"({"preset": "paper", "swarm": 100, "iterations": 5000})"))),
      403);
  EXPECT_EQ(p["field"], "planner.iterations");
  EXPECT_EQ(p["requested"], 500100);

  // The default preset's restarts multiply: 4 attempts of 500 × 101 plus refinement.
  const std::string deep = plan_body(R"({"swarm": 500, "iterations": 100})");
  p = problem_of(call(request(verb::post, "/api/plan", deep)), 403);
  api::PlanJob job = api::decode_plan(json::parse(deep));
  EXPECT_EQ(p["requested"], planner::evaluation_bound(job.request.options, planner::kPaperDims));
  EXPECT_GT(p["requested"].get<long>(), 4 * 500 * 101);

  // Refinement counts: 50 Gauss–Newton iterations from 3 starts, 4 attempts, stay under; with a
  // budget of 2,000 the preset itself is over, and the refinement is named.
  ctx_.anonymous.max_evaluations = 2000;
  p = problem_of(call(request(verb::post, "/api/plan", plan_body(R"({"refine_iterations": 50})"))),
                 403);
  EXPECT_EQ(p["field"], "planner.refine_iterations");
  // Nothing set but the default preset, over a budget of 2,000: the preset is what to change.
  p = problem_of(call(request(verb::post, "/api/plan", plan_body("{}"))), 403);
  EXPECT_EQ(p["field"], "planner.preset");
  EXPECT_EQ(
      call(request(verb::post, "/api/plan", plan_body(R"({"preset": "paper"})"))).result_int(),
      200u);
}

// The estimate follows the request's robot (the wrist searches 6 components, the paper's robot
// 4) and weighs a sensitivity term (an objective or planner.robustness): each evaluation then
// flies up to 2 × components more landings.
TEST_F(Strangers, TheEstimateFollowsTheRobotAndWeighsSensitivity) {
  const auto requested = [this](const std::string& body) {
    ctx_.anonymous.max_evaluations = 1;  // every plan is over: the answer says its estimate
    const json p = problem_of(call(request(verb::post, "/api/plan", body)), 403);
    return std::make_pair(p["requested"].get<long>(), p["field"].get<std::string>());
  };
  const PlannerOptionsDefaults d;
  EXPECT_EQ(requested(plan_body("{}")).first, d.paper_robot);
  EXPECT_EQ(requested(plan_body("{}", R"(, "robot": "wrist")")).first, d.wrist);
  const auto robust = requested(plan_body(R"({"robustness": 1})"));
  EXPECT_EQ(robust.first, d.paper_robot * 9);
  const auto sensitive = requested(plan_body(
      "{}", R"(, "robot": "wrist", "objectives": [{"quantity": "sensitivity", "goal": "min",)"
            R"( "weight": 1}])"));
  EXPECT_EQ(sensitive.first, d.wrist * 13);
  // With a budget between the two, the member named is the one that brings it down.
  ctx_.anonymous.max_evaluations = 10000;
  EXPECT_EQ(problem_of(call(request(verb::post, "/api/plan", plan_body(R"({"robustness": 1})"))),
                       403)["field"],
            "planner.robustness");
  EXPECT_EQ(problem_of(call(request(verb::post, "/api/plan",
                                    plan_body("{}", R"(, "objectives": [{"quantity":)"
                                                    R"( "sensitivity", "goal": "min", "weight": 1}])"))),
                       403)["field"],
            "objectives");
}

TEST_F(Strangers, APlanAtTheBudgetIsPlanned) {
  // The paper's preset is the swarm alone: 1000 × (199 + 1) = 200,000 exactly.
  const auto res =
      call(request(verb::post, "/api/plan",
                   plan_body(R"({"preset": "paper", "swarm": 1000, "iterations": 199})")));
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  EXPECT_EQ(json::parse(res.body())["evaluations"], 200000);
}

TEST_F(Strangers, TheCoachTokenLiftsTheBudget) {
  const std::string wide = plan_body(R"({"preset": "paper", "swarm": 1000, "iterations": 300})");
  const auto res = call(request(verb::post, "/api/plan", wide, with_token()));
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  EXPECT_EQ(json::parse(res.body())["evaluations"], 301000);
  // The token's own maximum still holds (swarm × (iterations + 1) ≤ 10,000,000).
  const auto huge =
      call(request(verb::post, "/api/plan", plan_body(R"({"swarm": 100000, "iterations": 1000})"),
                   with_token()));
  EXPECT_EQ(problem_of(huge, 400)["field"], "planner");
  // A wrong token is no token: the budget, and the detail says the token was wrong.
  const auto wrong = call(
      request(verb::post, "/api/plan", wide, {{"Authorization", "Bearer not-the-coach-token"}}));
  const json p = problem_of(wrong, 403);
  EXPECT_EQ(p["type"], "/problems/over-budget");
  EXPECT_NE(p["detail"].get<std::string>().find("not it"), std::string::npos) << p["detail"];
}

TEST_F(Strangers, ASimulationLongerThanTheBudgetIs403) {
  ASSERT_EQ(ctx_.anonymous.max_sim_seconds, 10.0);
  const json p = problem_of(call(request(verb::post, "/api/simulate", simulate_body(30.0))), 403);
  EXPECT_EQ(p["type"], "/problems/over-budget");
  EXPECT_EQ(p["field"], "duration");
  EXPECT_EQ(p["limit"], 10.0);
  EXPECT_EQ(p["requested"], 30.0);
  EXPECT_NE(p["detail"].get<std::string>().find("10 s"), std::string::npos) << p["detail"];
  EXPECT_EQ(call(request(verb::post, "/api/simulate", simulate_body(10.0))).result_int(), 200u);
  EXPECT_EQ(
      call(request(verb::post, "/api/simulate", simulate_body(30.0), with_token())).result_int(),
      200u);
  // Over the token's own maximum (60 s) stays a 400.
  EXPECT_EQ(
      problem_of(call(request(verb::post, "/api/simulate", simulate_body(61.0), with_token())),
                 400)["field"],
      "duration");
}

// ---------------------------------------------------------------- the rate limit

TEST_F(Strangers, TheBucketEmptiesThen429WithRetryAfterAndTheClockRefillsIt) {
  limit(2.0, 3.0);  // 2 a second, bursts of 3
  // A request that fails to decode still took its token: the limit comes before the handler.
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(call(request(verb::post, "/api/simulate", "{}")).result_int(), 400u) << i;
  }
  auto res = call(request(verb::post, "/api/simulate", simulate_body(1.0)));
  json p = problem_of(res, 429);
  EXPECT_EQ(p["type"], "/problems/too-many-requests");
  EXPECT_EQ(res[bhttp::field::retry_after], "1");  // half a second, rounded up
  EXPECT_EQ(p["retry_after"], 1);
  EXPECT_EQ(problem_of(call(request(verb::post, "/api/plan", plan_body("{}"))), 429)["status"],
            429);  // plan and simulate share the bucket

  clock_.advance(0.4);  // 0.8 of a token
  EXPECT_EQ(call(request(verb::post, "/api/simulate", simulate_body(1.0))).result_int(), 429u);
  clock_.advance(0.1);  // one whole token
  EXPECT_EQ(call(request(verb::post, "/api/simulate", simulate_body(1.0))).result_int(), 200u);
  EXPECT_EQ(call(request(verb::post, "/api/simulate", simulate_body(1.0))).result_int(), 429u);
  clock_.advance(60.0);  // full again: the burst, no more
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(call(request(verb::post, "/api/simulate", simulate_body(1.0))).result_int(), 200u);
  }
  EXPECT_EQ(call(request(verb::post, "/api/simulate", simulate_body(1.0))).result_int(), 429u);
}

TEST_F(Strangers, RetryAfterIsTheWaitForOneTokenRoundedUp) {
  limit(0.25, 1.0);  // one request every 4 s
  EXPECT_EQ(call(request(verb::post, "/api/simulate", "{}")).result_int(), 400u);
  auto res = call(request(verb::post, "/api/simulate", "{}"));
  ASSERT_EQ(res.result_int(), 429u);
  EXPECT_EQ(res[bhttp::field::retry_after], "4");
  clock_.advance(1.5);
  res = call(request(verb::post, "/api/simulate", "{}"));
  EXPECT_EQ(res[bhttp::field::retry_after], "3");  // 2.5 s left
  clock_.advance(2.5);
  EXPECT_EQ(call(request(verb::post, "/api/simulate", "{}")).result_int(), 400u);
}

TEST_F(Strangers, TheLimitIsPerClientOnComputeEndpointsAndNotForTheCoach) {
  limit(1.0, 1.0);
  EXPECT_EQ(call(request(verb::post, "/api/simulate", "{}"), "192.0.2.1").result_int(), 400u);
  EXPECT_EQ(call(request(verb::post, "/api/simulate", "{}"), "192.0.2.1").result_int(), 429u);
  // Another client has its own bucket.
  EXPECT_EQ(call(request(verb::post, "/api/simulate", "{}"), "192.0.2.2").result_int(), 400u);
  // Reads are not limited, nor is the coach (who takes no token: the bucket stays empty).
  EXPECT_EQ(call(request(verb::get, "/api/health"), "192.0.2.1").result_int(), 200u);
  EXPECT_EQ(call(request(verb::get, "/api/objectives"), "192.0.2.1").result_int(), 200u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(
        call(request(verb::post, "/api/simulate", "{}", with_token()), "192.0.2.1").result_int(),
        400u);
  }
  EXPECT_EQ(call(request(verb::post, "/api/simulate", "{}"), "192.0.2.1").result_int(), 429u);
  // A route's other methods (405) and unknown routes (404) take nothing either.
  EXPECT_EQ(call(request(verb::get, "/api/plan"), "192.0.2.3").result_int(), 405u);
  EXPECT_EQ(call(request(verb::post, "/api/simulate", "{}"), "192.0.2.3").result_int(), 400u);
}

TEST_F(Strangers, AdmitTakesTheTokenOnceForThePool) {
  limit(1.0, 2.0);
  http::ClientInfo client;
  client.key = "198.51.100.7";
  const auto req = request(verb::post, "/api/simulate", "{}");
  EXPECT_FALSE(http::admit(req, ctx_, client).has_value());
  client.admitted = true;
  EXPECT_EQ(http::handle(req, ctx_, client).result_int(), 400u);  // no second token taken
  client.admitted = false;
  EXPECT_FALSE(http::admit(req, ctx_, client).has_value());
  const auto refused = http::admit(req, ctx_, client);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->result_int(), 429u);
  EXPECT_EQ((*refused)[bhttp::field::retry_after], "1");
  // Not a compute route, or the coach: nothing to admit.
  EXPECT_FALSE(http::admit(request(verb::get, "/api/health"), ctx_, client).has_value());
  EXPECT_FALSE(
      http::admit(request(verb::post, "/api/plan", "{}", with_token()), ctx_, client).has_value());
}

TEST_F(Strangers, BucketsAreBoundedAndIdleOnesDropped) {
  http::RateLimit l;
  l.rate = 10.0;
  l.burst = 20.0;
  l.max_clients = 100;
  http::RateLimiter limiter(l, clock_.fn());
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(limiter.take("client-" + std::to_string(i)), 0);
  EXPECT_EQ(limiter.clients(), 100u);
  // The most recent keep their state: client-999 has 19 tokens left, then runs dry.
  for (int i = 0; i < 19; ++i) EXPECT_EQ(limiter.take("client-999"), 0);
  EXPECT_EQ(limiter.take("client-999"), 1);
  // Two seconds idle refill a bucket of 20 at 10/s: every idle bucket is dropped at the next use.
  clock_.advance(2.0);
  EXPECT_EQ(limiter.take("someone"), 0);
  EXPECT_EQ(limiter.clients(), 1u);
}

TEST_F(Strangers, ClientKeys) {
  namespace ip = boost::asio::ip;
  EXPECT_EQ(http::client_key(ip::make_address("203.0.113.9")), "203.0.113.9");
  EXPECT_EQ(http::client_key(ip::make_address("::ffff:203.0.113.9")), "203.0.113.9");
  // IPv6: one /64 is one client.
  EXPECT_EQ(http::client_key(ip::make_address("2001:db8:1:2:aaaa::1")), "2001:db8:1:2::/64");
  EXPECT_EQ(http::client_key(ip::make_address("2001:db8:1:2:ffff::7")), "2001:db8:1:2::/64");
  EXPECT_NE(http::client_key(ip::make_address("2001:db8:1:3::1")), "2001:db8:1:2::/64");
}

// Through a real connection and the plan pool: the session keys the bucket by the peer's
// address, and refuses before queueing.
TEST_F(Strangers, ThroughTheSessionAndThePlanPool) {
  limit(1.0, 2.0);
  boost::asio::thread_pool pool(1);
  auto pooled = std::make_shared<http::Listener>(
      ioc_, ctx_, boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0),
      &pool);
  const auto port = pooled->local_endpoint().port();
  pooled->run();
  HttpClient client(port);
  EXPECT_EQ(client.send(verb::post, "/api/simulate", simulate_body(0.5)).result_int(), 200u);
  EXPECT_EQ(client.send(verb::post, "/api/simulate", "{}").result_int(), 400u);
  const auto refused = client.send(verb::post, "/api/simulate", simulate_body(0.5));
  EXPECT_TRUE(is_problem(refused, 429));
  EXPECT_EQ(refused[bhttp::field::retry_after], "1");
  // Without the pool, the same bucket (the same address).
  EXPECT_TRUE(is_problem(http_request(port_, verb::post, "/api/plan", plan_body("{}")), 429));
  EXPECT_EQ(limiter_->clients(), 1u);
  // With the token: planned.
  EXPECT_EQ(client.send(verb::post, "/api/simulate", simulate_body(0.5), auth()).result_int(),
            200u);
  pooled->stop();
  pool.join();
}

// ---------------------------------------------------------------- 503

// Polls `done` until it holds or 30 s pass (a bound for a regression, not an assertion on time).
template <typename F>
bool eventually(F done) {
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (!done()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// A plan pool with room for one request: while its thread is held (a task the test releases) and
// one request waits for it, the next is answered 503 with Retry-After at once.
TEST_F(Strangers, AFullPlanPoolIs503WithRetryAfter) {
  boost::asio::thread_pool pool(1);
  http::ComputeQueue queue(1);
  ctx_.compute_queue = &queue;
  std::promise<void> release, holding;
  auto released = release.get_future().share();
  boost::asio::post(pool, [&holding, released] {
    holding.set_value();
    released.wait();
  });
  holding.get_future().wait();
  auto pooled = std::make_shared<http::Listener>(
      ioc_, ctx_, boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0),
      &pool);
  const auto port = pooled->local_endpoint().port();
  pooled->run();
  const std::string body = simulate_body(0.5);
  HttpClient waiting(port);
  waiting.send_raw(
      "POST /api/simulate HTTP/1.1\r\nHost: 127.0.0.1\r\n"
      "Content-Type: application/json\r\nContent-Length: " +
      std::to_string(body.size()) + "\r\n\r\n" + body);
  ASSERT_TRUE(eventually([&] { return queue.used() == 1; }));
  const auto refused = http_request(port, verb::post, "/api/simulate", body);
  EXPECT_TRUE(is_problem(refused, 503));
  EXPECT_EQ(refused[bhttp::field::retry_after], std::to_string(http::kRetryAfterPoolFull));
  EXPECT_NE(refused.body().find("plan pool is full"), std::string::npos) << refused.body();
  release.set_value();
  EXPECT_EQ(waiting.receive().result_int(), 200u);
  ASSERT_TRUE(eventually([&] { return queue.used() == 0; }));
  EXPECT_EQ(http_request(port, verb::post, "/api/simulate", body).result_int(), 200u);
  pooled->stop();
  pool.join();
  ctx_.compute_queue = nullptr;
}

TEST_F(Strangers, Every503CarriesRetryAfter) {
  // No store, no services: the routes that need them.
  AppContext bare;
  bare.coach_token = kToken;
  for (const auto& [method, target] :
       {std::pair{verb::get, "/api/matches"}, std::pair{verb::get, "/api/strategies"},
        std::pair{verb::post, "/api/matches"}}) {
    const auto res = http::handle(request(method, target, "{}", with_token()), bare);
    problem_of(res, 503);
    EXPECT_EQ(res[bhttp::field::retry_after], std::to_string(http::kRetryAfterUnavailable))
        << target;
  }
  // A full match queue (none may wait), and a training service that is shutting down.
  service::MatchServiceOptions none;
  none.workers = 1;
  none.max_queued = 0;
  service::MatchService full(*store_, *settings_, &hub_, none);
  ctx_.matches = &full;
  auto res = call(request(verb::post, "/api/matches",
                          R"({"strategy": "random", "opponent": "beginner", "best_of": 1})",
                          with_token()));
  EXPECT_NE(problem_of(res, 503)["detail"].get<std::string>().find("too many"), std::string::npos);
  EXPECT_EQ(res[bhttp::field::retry_after], "5");
  ctx_.matches = matches_.get();
  training_->stop_all_and_wait();
  const json drill =
      json::parse(read_file(fs::path(PINGPONG_EXAMPLES_DIR) / "drill_forehand_backhand.json"));
  res = call(request(verb::post, "/api/training-sessions",
                     json{{"drill", drill}, {"strategy", "random"}}.dump(), with_token()));
  problem_of(res, 503);
  EXPECT_EQ(res[bhttp::field::retry_after], "5");
}

// ---------------------------------------------------------------- CORS

const Headers kPreflight = {{"Origin", "https://coach.example"},
                            {"Access-Control-Request-Method", "POST"},
                            {"Access-Control-Request-Headers", "authorization, content-type"}};

bool has_any_cors_header(const http::Response& res) {
  for (const auto& f : res) {
    std::string name(f.name_string());
    for (char& c : name) c = static_cast<char>(std::tolower(c));
    if (name.rfind("access-control-", 0) == 0) return true;
  }
  return false;
}

TEST_F(Strangers, CorsIsOffByDefault) {
  ASSERT_TRUE(ctx_.cors_origins.empty());
  const auto get = call(request(verb::get, "/api/health", {}, {{"Origin", "https://a.example"}}));
  EXPECT_EQ(get.result_int(), 200u);
  EXPECT_FALSE(has_any_cors_header(get));
  EXPECT_EQ(get.find(bhttp::field::vary), get.end());
  const auto pre = call(request(verb::options, "/api/plan", {}, kPreflight));
  EXPECT_EQ(pre.result_int(), 405u);  // no preflight answered
  EXPECT_FALSE(has_any_cors_header(pre));
}

TEST_F(Strangers, APreflightFromAnAllowedOriginIsAnswered) {
  ctx_.cors_origins = {"https://coach.example", "http://localhost:5173"};
  auto res = call(request(verb::options, "/api/plan", {}, kPreflight));
  EXPECT_EQ(res.result_int(), 204u) << res.body();
  EXPECT_EQ(res[bhttp::field::access_control_allow_origin], "https://coach.example");
  EXPECT_EQ(res[bhttp::field::access_control_allow_methods], "POST");
  EXPECT_EQ(res[bhttp::field::access_control_allow_headers],
            "Authorization, Content-Type, If-Match, If-None-Match");
  EXPECT_EQ(res[bhttp::field::access_control_max_age], std::to_string(http::kCorsMaxAge));
  EXPECT_EQ(res[bhttp::field::vary], "Origin");
  EXPECT_EQ(res.find(bhttp::field::access_control_allow_credentials), res.end());
  EXPECT_TRUE(res.body().empty());
  // The path's own methods; the origin echoed as sent (compared without case).
  res = call(
      request(verb::options, "/api/matches/7", {},
              {{"Origin", "http://LOCALHOST:5173"}, {"Access-Control-Request-Method", "GET"}}));
  EXPECT_EQ(res.result_int(), 204u);
  EXPECT_EQ(res[bhttp::field::access_control_allow_origin], "http://LOCALHOST:5173");
  EXPECT_EQ(res[bhttp::field::access_control_allow_methods], "GET, HEAD");
  res = call(request(verb::options, "/api/matches", {}, kPreflight));
  EXPECT_EQ(res[bhttp::field::access_control_allow_methods], "POST, GET, HEAD");
  // No such route: 404 (not an ok status, so the browser does not send the request), no methods.
  res = call(request(verb::options, "/api/nothing", {}, kPreflight));
  EXPECT_EQ(res.result_int(), 404u);
  EXPECT_EQ(res.find(bhttp::field::access_control_allow_methods), res.end());
}

TEST_F(Strangers, APreflightFromAnotherOriginIsRefused) {
  ctx_.cors_origins = {"https://coach.example"};
  for (const std::string origin :
       {"https://evil.example", "https://coach.example.evil", "http://coach.example", "null"}) {
    Headers h = kPreflight;
    h[0].second = origin;
    const auto res = call(request(verb::options, "/api/plan", {}, h));
    problem_of(res, 403);
    EXPECT_FALSE(has_any_cors_header(res)) << origin;
    EXPECT_EQ(res[bhttp::field::vary], "Origin");
  }
}

TEST_F(Strangers, CorsHeadersOnAnswersToAnAllowedOrigin) {
  ctx_.cors_origins = {"https://coach.example"};
  const Headers from = {{"Origin", "https://coach.example"}};
  auto res = call(request(verb::get, "/api/health", {}, from));
  EXPECT_EQ(res[bhttp::field::access_control_allow_origin], "https://coach.example");
  EXPECT_NE(res[bhttp::field::access_control_expose_headers].find("Retry-After"),
            std::string::npos);
  EXPECT_EQ(res[bhttp::field::vary], "Origin");
  EXPECT_EQ(res.find(bhttp::field::access_control_allow_credentials), res.end());
  // Errors too, so that the page can read them (a 429's Retry-After, a 401).
  limit(1.0, 1.0);
  call(request(verb::post, "/api/simulate", "{}", from));
  res = call(request(verb::post, "/api/simulate", "{}", from));
  EXPECT_EQ(res.result_int(), 429u);
  EXPECT_EQ(res[bhttp::field::access_control_allow_origin], "https://coach.example");
  res = call(request(verb::put, "/api/objectives", "{}", from));
  EXPECT_EQ(res.result_int(), 401u);
  EXPECT_EQ(res[bhttp::field::access_control_allow_origin], "https://coach.example");
  // Another origin: the answer, without Allow-Origin (the browser keeps it from the page).
  res = call(request(verb::get, "/api/health", {}, {{"Origin", "https://evil.example"}}));
  EXPECT_EQ(res.result_int(), 200u);
  EXPECT_FALSE(has_any_cors_header(res));
  EXPECT_EQ(res[bhttp::field::vary], "Origin");
  // The dashboard's files are CORS-enabled alike.
  res = call(request(verb::get, "/app.js", {}, from));
  EXPECT_EQ(res.result_int(), 200u);
  EXPECT_EQ(res[bhttp::field::access_control_allow_origin], "https://coach.example");
}

TEST_F(Strangers, CorsOriginsAreValidated) {
  std::string why;
  EXPECT_EQ(http::normalize_origin("https://Coach.Example:8443", &why),
            "https://coach.example:8443");
  EXPECT_EQ(http::normalize_origin("http://[::1]:8080", &why), "http://[::1]:8080");
  for (const std::string bad :
       {"*", "coach.example", "https://coach.example/", "https://coach.example/app", "ftp://x",
        "https://", "https://a b"}) {
    why.clear();
    EXPECT_FALSE(http::normalize_origin(bad, &why).has_value()) << bad;
    EXPECT_FALSE(why.empty()) << bad;
  }
}

// ---------------------------------------------------------------- HEAD

TEST_F(Strangers, HeadIsGetWithoutTheBody) {
  // (Not /api/health: its uptime, and so its length, changes between the two.)
  for (const std::string target :
       {"/api/objectives", "/api/strategies", "/api/openapi.json", "/api/matches?page_size=5"}) {
    const auto get = call(request(verb::get, target));
    const auto head = call(request(verb::head, target));
    ASSERT_EQ(get.result_int(), 200u) << target;
    EXPECT_EQ(head.result_int(), 200u) << target;
    EXPECT_TRUE(head.body().empty()) << target;
    EXPECT_EQ(head[bhttp::field::content_length], std::to_string(get.body().size())) << target;
    EXPECT_EQ(head[bhttp::field::content_type], get[bhttp::field::content_type]) << target;
  }
  // Errors alike: a 404, a 405 with its Allow (HEAD of a POST route), a 400.
  auto head = call(request(verb::head, "/api/matches/999"));
  EXPECT_EQ(head.result_int(), 404u);
  EXPECT_TRUE(head.body().empty());
  EXPECT_NE(head[bhttp::field::content_length], "0");
  head = call(request(verb::head, "/api/plan"));
  EXPECT_EQ(head.result_int(), 405u);
  EXPECT_EQ(head[bhttp::field::allow], "POST");
  head = call(request(verb::head, "/api/health?x=1"));
  EXPECT_EQ(head.result_int(), 400u);
  EXPECT_TRUE(head.body().empty());
  // A query parameter that is not UTF-8 (found by fuzz_http_router: it made a 500 whose body a
  // HEAD kept): a 400 naming it, with U+FFFD for the bad byte, valid JSON; HEAD without a body.
  const std::string bad = "/api/matches?p\xaage_ner";
  const auto get = call(request(verb::get, bad));
  EXPECT_EQ(get.result_int(), 400u);
  const auto problem = nlohmann::json::parse(get.body(), nullptr, false);
  ASSERT_FALSE(problem.is_discarded()) << get.body();
  EXPECT_EQ(problem["status"], 400);
  EXPECT_NE(get.body().find("\xef\xbf\xbd"), std::string::npos) << get.body();  // U+FFFD
  head = call(request(verb::head, bad));
  EXPECT_EQ(head.result_int(), 400u);
  EXPECT_TRUE(head.body().empty());
}

// Over a kept-alive connection: HEAD's framing leaves the connection usable for the next GET.
TEST_F(Strangers, HeadOverAConnectionForApiAndStaticFiles) {
  HttpClient client(port_);
  for (const std::string target : {"/api/strategies", "/api/objectives", "/app.js", "/", "/sub/"}) {
    const auto get = client.send(verb::get, target);
    const auto head = client.send(verb::head, target);
    ASSERT_EQ(get.result_int(), 200u) << target;
    EXPECT_EQ(head.result_int(), 200u) << target;
    EXPECT_EQ(head[bhttp::field::content_length], std::to_string(get.body().size())) << target;
    EXPECT_EQ(head[bhttp::field::content_type], get[bhttp::field::content_type]) << target;
    EXPECT_TRUE(head.body().empty()) << target;
  }
  const auto health = client.send(verb::head, "/api/health");
  EXPECT_EQ(health.result_int(), 200u);
  EXPECT_NE(health[bhttp::field::content_length], "");
  EXPECT_EQ(client.send(verb::get, "/api/health").result_int(), 200u);
}

// The OpenAPI document names the 429 of the compute routes and the 503's Retry-After.
TEST_F(Strangers, OpenApiDocumentsTheNewAnswers) {
  const json& doc = http::openapi_document();
  for (const std::string path : {"/api/plan", "/api/simulate"}) {
    const json& responses = doc["paths"][path]["post"]["responses"];
    ASSERT_TRUE(responses.contains("429")) << path;
    EXPECT_TRUE(responses["429"]["headers"].contains("Retry-After")) << path;
    EXPECT_TRUE(responses.contains("403")) << path;
  }
  EXPECT_TRUE(
      doc["paths"]["/api/matches"]["post"]["responses"]["503"]["headers"].contains("Retry-After"));
  EXPECT_FALSE(doc["paths"]["/api/health"]["get"]["responses"].contains("429"));
}

}  // namespace
}  // namespace pingpong::testing
