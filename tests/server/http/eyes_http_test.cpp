// The robot's eyes through the REST API and the match events (issue 16): "sensing" and
// "camera" on POST /api/matches and /api/training-sessions, refused with problem+json naming the
// field; the Match's sensing, camera, robot losses and median errors; the strikes' frames,
// plans and estimate errors; ball_incoming's frames and track and strike_planned's sensing.
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tests/server/http/server_fixture.hpp"
#include "tests/server/ws/recorder.hpp"

namespace pingpong::testing {
namespace {

using nlohmann::json;

class EyesHttpTest : public ServerFixture {
 protected:
  void SetUp() override {
    ServerFixture::SetUp();
    recorder_ = std::make_shared<Recorder>();
    hub_.subscribe_all(recorder_);
  }

  json wait_until_over(const std::string& target, std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    json body;
    while (std::chrono::steady_clock::now() < deadline) {
      const auto res = get(target);
      EXPECT_EQ(res.result_int(), 200u) << res.body();
      body = body_of(res);
      if (body.value("status", std::string()) != "running") return body;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << target << " still running after " << limit.count() << " s";
    return body;
  }

  std::shared_ptr<Recorder> recorder_;
};

const char* kDrill = R"({"name": "two", "balls": [{"placement": [0.3, -0.9], "speed": 5.5,
    "spin": "topspin", "spin_amount": 30, "repeat": 3}]})";

TEST_F(EyesHttpTest, BadCameraSettingsAre400NamingTheField) {
  const std::string head = R"({"strategy": "corner", "opponent": "beginner", "best_of": 1, )";
  const auto match = [&](const std::string& tail) { return post("/api/matches", head + tail); };
  EXPECT_TRUE(is_problem(match(R"("camera": {"hz": 0}})"), 400, "camera.hz"));
  EXPECT_TRUE(is_problem(match(R"("camera": {"hz": "fast"}})"), 400, "camera.hz"));
  EXPECT_TRUE(is_problem(match(R"("camera": {"sigma": -0.002}})"), 400, "camera.sigma"));
  EXPECT_TRUE(is_problem(match(R"("camera": {"latency": 1}})"), 400, "camera.latency"));
  EXPECT_TRUE(is_problem(match(R"("camera": {"rate": 100}})"), 400, "camera.rate"));
  EXPECT_TRUE(is_problem(match(R"("camera": 200})"), 400, "camera"));
  EXPECT_TRUE(is_problem(match(R"("sensing": "sonar"})"), 400, "sensing"));
  EXPECT_TRUE(is_problem(match(R"("sensing": "state", "camera": {"hz": 100}})"), 400, "camera"));
  const auto bad = match(R"("camera": {"hz": 0}})");
  // The field in "field", the reason in "detail".
  EXPECT_NE(body_of(bad)["detail"].get<std::string>().find("> 0"), std::string::npos) << bad.body();
  const std::string train = std::string(R"({"strategy": "corner", "drill": )") + kDrill + ", ";
  EXPECT_TRUE(is_problem(post("/api/training-sessions", train + R"("camera": {"hz": 0}})"), 400,
                         "camera.hz"));
  EXPECT_TRUE(is_problem(post("/api/training-sessions", train + R"("camera": {"latency": 0.5}})"),
                         400, "camera.latency"));
  EXPECT_TRUE(
      is_problem(post("/api/training-sessions", train + R"("sensing": 1})"), 400, "sensing"));
  // Nothing was started.
  EXPECT_EQ(body_of(get("/api/matches"))["matches"].size(), 0u);
  EXPECT_EQ(body_of(get("/api/training-sessions"))["training_sessions"].size(), 0u);
}

TEST_F(EyesHttpTest, ACameraMatchReportsWhatTheRobotKnew) {
  const auto created = post("/api/matches", R"({"strategy": "corner", "opponent": "beginner",
      "best_of": 1, "seed": 9, "camera": {"hz": 150, "sigma": 0.003}})");
  ASSERT_EQ(created.result_int(), 201u) << created.body();
  const json m = body_of(created);
  EXPECT_EQ(m["sensing"], "camera");
  EXPECT_EQ(m["camera"], json({{"hz", 150.0}, {"sigma", 0.003}, {"latency", 0.01}}));
  EXPECT_TRUE(m["robot_losses"].is_null()) << "null until the match is over";
  const std::string id = m["id"].dump();
  const json done = wait_until_over("/api/matches/" + id, std::chrono::seconds(180));
  ASSERT_EQ(done["status"], "finished") << done.dump();
  EXPECT_EQ(done["camera"], m["camera"]);
  ASSERT_TRUE(done["robot_losses"].is_object()) << done.dump();
  for (const char* k : {"infeasible", "missed", "out", "net"}) {
    EXPECT_TRUE(done["robot_losses"][k].is_number_integer()) << k;
  }
  ASSERT_TRUE(done["median_estimate_error"].is_object()) << done.dump();
  EXPECT_GT(done["median_estimate_error"]["velocity"].get<double>(), 0.0);
  EXPECT_GE(done["median_plans"].get<double>(), 1.0);
  EXPECT_EQ(body_of(get("/api/matches"))["matches"][0]["sensing"], "camera");

  // The stored strikes: returns were seen through frames, the serves' tosses were not.
  const json rallies = body_of(get("/api/matches/" + id + "/rallies?page_size=200"));
  int returns = 0, with_error = 0;
  for (const auto& rally : rallies["rallies"]) {
    for (const auto& s : rally["strikes"]) {
      ASSERT_TRUE(s.contains("frames") && s.contains("plans") && s.contains("estimate_error"));
      if (s["serve"].get<bool>()) {
        EXPECT_EQ(s["frames"], 0);
        continue;
      }
      ++returns;
      EXPECT_GT(s["frames"].get<int>(), 0) << s.dump();
      EXPECT_GE(s["plans"].get<int>(), 1) << s.dump();
      if (s["feasible"].get<bool>()) {
        ASSERT_TRUE(s["estimate_error"].is_object()) << s.dump();
        EXPECT_GE(s["estimate_error"]["position"].get<double>(), 0.0);
        ++with_error;
      }
    }
  }
  EXPECT_GT(returns, 0);
  EXPECT_GT(with_error, 0);

  // The events: each return's ball_incoming carries the frames the robot used and the filter's
  // track (a standard deviation per axis); strike_planned says how it was seen.
  const auto events = recorder_->events(m["id"].get<std::int64_t>());
  int incoming = 0, planned = 0;
  for (const auto& e : events) {
    const json& p = e.at("payload");
    if (e.at("type") == "ball_incoming" && !p.at("serve").get<bool>()) {
      ++incoming;
      const json& frames = p.at("frames");
      const json& track = p.at("track");
      ASSERT_FALSE(frames.empty()) << p.dump();
      // The filter's estimate after each frame once it has enough of them.
      ASSERT_FALSE(track.empty()) << p.dump();
      ASSERT_LE(track.size(), frames.size());
      double last = -1.0;
      for (const auto& f : frames) {
        const double t = f.at("t").get<double>();
        EXPECT_GT(t, last);
        last = t;
        EXPECT_EQ(f.at("p").size(), 3u);
        // Frames every 1/150 s from the sender's strike.
        EXPECT_NEAR(std::remainder(t, 1.0 / 150.0), 0.0, 1e-9) << t;
      }
      double previous = -1.0;
      for (const auto& q : track) {
        const double t = q.at("t").get<double>();
        EXPECT_GT(t, previous);
        previous = t;
        EXPECT_GE(t, frames.front().at("t").get<double>() - 1e-12);
        EXPECT_LE(t, last + 1e-12);
        ASSERT_EQ(q.at("p").size(), 3u);
        ASSERT_EQ(q.at("sd").size(), 3u);
        for (const auto& sd : q.at("sd")) EXPECT_GE(sd.get<double>(), 0.0);
      }
      EXPECT_TRUE(p.at("observed_bounce_time").is_number());
    }
    if (e.at("type") == "strike_planned") {
      ++planned;
      EXPECT_EQ(p.at("sensing"), p.at("serve").get<bool>() ? "state" : "camera") << p.dump();
      EXPECT_TRUE(p.at("frames").is_number_integer());
      EXPECT_TRUE(p.at("plans").is_number_integer());
      EXPECT_TRUE(p.contains("estimate_error"));
    }
  }
  EXPECT_GT(incoming, 0);
  EXPECT_GT(planned, 0);
}

TEST_F(EyesHttpTest, AStateMatchAndACameraDrillAreStoredAsSuch) {
  const auto created = post("/api/matches", R"({"strategy": "corner", "opponent": "beginner",
      "best_of": 1, "seed": 9, "sensing": "state"})");
  ASSERT_EQ(created.result_int(), 201u) << created.body();
  const json m = body_of(created);
  EXPECT_EQ(m["sensing"], "state");
  EXPECT_TRUE(m["camera"].is_null());

  const auto t =
      post("/api/training-sessions", std::string(R"({"strategy": "corner", "seed": 2, "drill": )") +
                                         kDrill + R"(, "camera": {"hz": 250}})");
  ASSERT_EQ(t.result_int(), 201u) << t.body();
  const json session = body_of(t);
  EXPECT_EQ(session["sensing"], "camera");
  EXPECT_EQ(session["camera"]["hz"], 250.0);
  const json done =
      wait_until_over("/api/training-sessions/" + session["id"].dump(), std::chrono::seconds(120));
  ASSERT_EQ(done["status"], "finished") << done.dump();
  EXPECT_TRUE(done["median_estimate_error"].is_object()) << done.dump();
  ASSERT_EQ(done["balls"].size(), 3u);
  for (const auto& b : done["balls"]) {
    if (!b["feasible"].get<bool>()) continue;
    EXPECT_GT(b["frames"].get<int>(), 0) << b.dump();
    EXPECT_TRUE(b["estimate_error"].is_object()) << b.dump();
  }

  const json over = wait_until_over("/api/matches/" + m["id"].dump(), std::chrono::seconds(180));
  EXPECT_EQ(over["sensing"], "state");
  const json rallies = body_of(get("/api/matches/" + m["id"].dump() + "/rallies?page_size=200"));
  for (const auto& rally : rallies["rallies"]) {
    for (const auto& s : rally["strikes"]) EXPECT_EQ(s["frames"], 0) << s.dump();
  }
  for (const auto& e : recorder_->events(m["id"].get<std::int64_t>())) {
    if (e.at("type") == "ball_incoming") {
      EXPECT_TRUE(e.at("payload").at("frames").empty());
    }
    if (e.at("type") == "strike_planned") {
      EXPECT_EQ(e.at("payload").at("sensing"), "state");
    }
  }
}

}  // namespace
}  // namespace pingpong::testing
