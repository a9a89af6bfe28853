// `pingpong serve` as a child process: it starts, prints the dashboard's URL, answers, and on
// SIGTERM stops the running match (marked stopped), closes the database cleanly and exits 0.
// Killed with SIGKILL while realtime matches are being written, it leaves a sound file that
// holds every rally a watcher saw end, and a restart marks those matches aborted.
#include <signal.h>
#include <sys/wait.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <cstdlib>
#include <map>
#include <optional>
#include <regex>
#include <thread>
#include <tuple>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/server/http/http_client.hpp"
#include "tests/server/http/serve_child.hpp"
#include "tests/server/http/ws_watcher.hpp"
#include "tests/support/cli_fixture.hpp"

namespace pingpong::testing {
namespace {

using nlohmann::json;

class ServeTest : public CliFixture {
 protected:
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    CliFixture::TearDown();
  }

  // Starts `pingpong serve args…` with its output in files of the test's folder, and `env`
  // (name, value pairs) added to its environment.
  void start(const std::vector<std::string>& args,
             const std::vector<std::pair<std::string, std::string>>& env = {}) {
    out_ = dir_ / "serve.out";
    err_ = dir_ / "serve.err";
    // A restart must not read the earlier run's dashboard line before the child truncates it.
    fs::remove(out_);
    fs::remove(err_);
    pid_ = spawn_serve(PINGPONG_BIN, args, out_, err_, env);
    ASSERT_GE(pid_, 0);
  }

  // The URL line, once it is printed (empty after `limit`).
  std::string wait_for_url(std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string out = read_file(out_);
      if (out.find('\n') != std::string::npos) return out.substr(0, out.find('\n'));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return {};
  }

  // The exit status (-1: killed or still running after `limit`).
  int wait_exit(std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }

  // Waits for the dashboard line and answers the port and the token from it.
  std::pair<unsigned short, std::string> wait_for_port_and_token() {
    const std::string line = wait_for_url(std::chrono::seconds(30));
    std::smatch m;
    if (!std::regex_match(line, m, std::regex(R"(dashboard: http://127\.0\.0\.1:(\d+)/\?token=(\S+))"))) {
      ADD_FAILURE() << "no dashboard line: \"" << line << "\"; " << read_file(err_);
      return {0, {}};
    }
    return {static_cast<unsigned short>(std::stoi(m[1].str())), m[2].str()};
  }

  pid_t pid_ = -1;
  fs::path out_, err_;
};

TEST_F(ServeTest, StartsAnswersAndStopsCleanlyOnSigterm) {
  const fs::path db = dir_ / "data" / "server.db";  // the folder is created
  start({"--port", "0", "--db", db.string(), "--web", "", "--threads", "2"});
  const std::string line = wait_for_url(std::chrono::seconds(30));
  ASSERT_FALSE(line.empty()) << read_file(err_);
  std::smatch m;
  ASSERT_TRUE(std::regex_match(line, m,
                               std::regex(R"(dashboard: http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{32}))")))
      << line;
  const auto port = static_cast<unsigned short>(std::stoi(m[1].str()));
  const std::string token = m[2].str();

  const auto health = http_request(port, bhttp::verb::get, "/api/health");
  ASSERT_EQ(health.result_int(), 200u) << health.body();
  EXPECT_EQ(json::parse(health.body())["database"], "ok");

  // The printed token is the coach's; a realtime match will still be running at SIGTERM.
  const auto created = http_request(
      port, bhttp::verb::post, "/api/matches",
      R"({"strategy": "corner", "opponent": "beginner", "best_of": 7, "seed": 1, "pace": "realtime"})",
      {{"Authorization", "Bearer " + token}});
  ASSERT_EQ(created.result_int(), 201u) << created.body();
  const auto id = json::parse(created.body())["id"].get<std::int64_t>();
  EXPECT_EQ(http_request(port, bhttp::verb::post, "/api/matches", "{}",
                         {{"Authorization", "Bearer wrong"}})
                .result_int(),
            403u);

  ASSERT_EQ(kill(pid_, SIGTERM), 0);
  EXPECT_EQ(wait_exit(std::chrono::seconds(30)), 0) << read_file(err_);

  SQLite::Database check(db.string(), SQLite::OPEN_READONLY);
  EXPECT_EQ(check.execAndGet("PRAGMA integrity_check").getString(), "ok");
  SQLite::Statement status(check, "SELECT status FROM matches WHERE id = ?");
  status.bind(1, static_cast<std::int64_t>(id));
  ASSERT_TRUE(status.executeStep());
  EXPECT_EQ(status.getColumn(0).getString(), "stopped");
  EXPECT_FALSE(fs::exists(db.string() + "-wal") && fs::file_size(db.string() + "-wal") > 0)
      << "the WAL was not checkpointed: the database was not closed cleanly";
}

TEST_F(ServeTest, RefusesAPortInUseAndBadArguments) {
  start({"--port", "0", "--db", (dir_ / "a.db").string(), "--web", "", "--coach-token", "a-coach-token-of-24ch"});
  const std::string line = wait_for_url(std::chrono::seconds(30));
  ASSERT_FALSE(line.empty()) << read_file(err_);
  EXPECT_NE(line.find("?token=a-coach-token-of-24ch"), std::string::npos) << line;
  const std::string port = line.substr(line.rfind(':') + 1, line.find('/', line.rfind(':')) -
                                                                line.rfind(':') - 1);
  const Result taken = run({"serve", "--port", port, "--db", (dir_ / "b.db").string(), "--web", ""});
  EXPECT_EQ(taken.exit_code, 1);
  EXPECT_NE(taken.err.find("cannot listen"), std::string::npos) << taken.err;
  const Result bad_host = run({"serve", "--host", "localhost:1", "--db", (dir_ / "c.db").string()});
  EXPECT_EQ(bad_host.exit_code, 2);
  EXPECT_NE(bad_host.err.find("host"), std::string::npos) << bad_host.err;
  // A guessable token is refused: at least 16 characters.
  const Result short_token =
      run({"serve", "--db", (dir_ / "d.db").string(), "--coach-token", "tok"});
  EXPECT_EQ(short_token.exit_code, 2);
  EXPECT_NE(short_token.err.find("coach-token: must be 16"), std::string::npos) << short_token.err;
  ASSERT_EQ(kill(pid_, SIGINT), 0);
  EXPECT_EQ(wait_exit(std::chrono::seconds(30)), 0) << read_file(err_);
}

TEST_F(ServeTest, TakesTheCoachTokenFromTheEnvironment) {
  start({"--port", "0", "--db", (dir_ / "e.db").string(), "--web", ""},
        {{"PINGPONG_COACH_TOKEN", "token-from-the-environment"}});
  const std::string line = wait_for_url(std::chrono::seconds(30));
  ASSERT_FALSE(line.empty()) << read_file(err_);
  EXPECT_NE(line.find("?token=token-from-the-environment"), std::string::npos) << line;
  ASSERT_EQ(kill(pid_, SIGTERM), 0);
  EXPECT_EQ(wait_exit(std::chrono::seconds(30)), 0) << read_file(err_);
}

// issue 19's options: the defaults (the anonymous budget on, 20 requests/s, CORS off), and each
// option taking effect. The rate is set so low that nothing refills during the test (one token
// in 1000 s): which request is refused does not depend on how fast the machine is.
TEST_F(ServeTest, BoundsWhatStrangersMayAskAndTakesItsOptions) {
  start({"--port", "0", "--db", (dir_ / "s.db").string(), "--web", ""});
  auto [port, token] = wait_for_port_and_token();
  ASSERT_NE(port, 0);
  const std::string ball =
      R"("ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0]}, "target": [-0.3, 1.0])";
  const std::string wide = "{" + ball + R"(, "planner": {"preset": "paper", "swarm": 1000, "iterations": 300}})";
  auto res = http_request(port, bhttp::verb::post, "/api/plan", wide);
  EXPECT_EQ(res.result_int(), 403u) << res.body();
  EXPECT_EQ(json::parse(res.body())["field"], "planner.swarm");
  EXPECT_EQ(json::parse(res.body())["limit"], 200000);
  res = http_request(port, bhttp::verb::options, "/api/plan", {},
                     {{"Origin", "https://coach.example"},
                      {"Access-Control-Request-Method", "POST"}});
  EXPECT_EQ(res.result_int(), 405u);  // CORS off
  EXPECT_NE(read_file(err_).find("without the coach token: plans up to 200000 evaluations, "
                                 "simulations up to 10 s, 20 requests/s per address (burst 40); "
                                 "CORS off"),
            std::string::npos)
      << read_file(err_);
  ASSERT_EQ(kill(pid_, SIGTERM), 0);
  ASSERT_EQ(wait_exit(std::chrono::seconds(30)), 0) << read_file(err_);

  start({"--port", "0", "--db", (dir_ / "s.db").string(), "--web", "",
         "--anonymous-max-evaluations", "1000", "--anonymous-max-sim-seconds", "2",
         "--rate-limit", "0.001", "--rate-burst", "3", "--cors-origin", "https://Coach.Example",
         "--cors-origin", "http://localhost:5173"});
  std::tie(port, token) = wait_for_port_and_token();
  ASSERT_NE(port, 0);
  // The default preset (2,571 evaluations at most) is over 1,000; the paper's (210) is not.
  res = http_request(port, bhttp::verb::post, "/api/plan", "{" + ball + "}");
  EXPECT_EQ(res.result_int(), 403u) << res.body();
  EXPECT_EQ(json::parse(res.body())["field"], "planner.preset");
  res = http_request(port, bhttp::verb::post, "/api/simulate",
                     R"({"ball": {"position": [0, -0.4, 0.1], "velocity": [0, 0, 0]}, "duration": 3})");
  EXPECT_EQ(res.result_int(), 403u) << res.body();
  EXPECT_EQ(json::parse(res.body())["field"], "duration");
  res = http_request(port, bhttp::verb::post, "/api/plan",
                     "{" + ball + R"(, "planner": {"preset": "paper"}})");
  EXPECT_EQ(res.result_int(), 200u) << res.body();
  // Three requests took the burst of 3: the fourth waits for a token (1000 s).
  res = http_request(port, bhttp::verb::post, "/api/plan",
                     "{" + ball + R"(, "planner": {"preset": "paper"}})",
                     {{"Origin", "https://coach.example"}});
  EXPECT_EQ(res.result_int(), 429u) << res.body();
  EXPECT_EQ(res[bhttp::field::retry_after], "1000");
  EXPECT_EQ(res[bhttp::field::access_control_allow_origin], "https://coach.example");
  // The coach is neither limited nor bounded.
  res = http_request(port, bhttp::verb::post, "/api/plan", "{" + ball + "}",
                     {{"Authorization", "Bearer " + token}});
  EXPECT_EQ(res.result_int(), 200u) << res.body();
  res = http_request(port, bhttp::verb::options, "/api/matches", {},
                     {{"Origin", "http://localhost:5173"},
                      {"Access-Control-Request-Method", "POST"}});
  EXPECT_EQ(res.result_int(), 204u);
  EXPECT_EQ(res[bhttp::field::access_control_allow_origin], "http://localhost:5173");
  res = http_request(port, bhttp::verb::options, "/api/matches", {},
                     {{"Origin", "https://other.example"},
                      {"Access-Control-Request-Method", "POST"}});
  EXPECT_EQ(res.result_int(), 403u);
  ASSERT_EQ(kill(pid_, SIGTERM), 0);
  EXPECT_EQ(wait_exit(std::chrono::seconds(30)), 0) << read_file(err_);

  // Bad values: exit 2 naming the option.
  for (const std::string origin : {"*", "https://coach.example/", "coach.example"}) {
    const Result bad = run({"serve", "--db", (dir_ / "t.db").string(), "--cors-origin", origin});
    EXPECT_EQ(bad.exit_code, 2) << origin;
    EXPECT_NE(bad.err.find("cors-origin"), std::string::npos) << bad.err;
  }
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--rate-limit", "-1"}, {"--rate-burst", "0"},
        {"--anonymous-max-evaluations", "0"}, {"--anonymous-max-sim-seconds", "61"},
        {"--db-outage-wait", "-1"}, {"--db-outage-wait", "soon"}, {"--db-outage-wait", "3601"}}) {
    std::vector<std::string> argv = {"serve", "--db", (dir_ / "t.db").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    const Result bad = run(argv);
    EXPECT_NE(bad.exit_code, 0) << args[0];
    EXPECT_NE(bad.err.find(args[0]), std::string::npos) << bad.err;
  }
}

// issue 10's crash test: SIGKILL while two realtime matches are being written. A point is announced
// only after its rally is committed, so every rally a watcher saw end must be in the file, with the
// strikes that were announced for it; the file passes integrity_check; a restart marks both
// matches aborted and serves their rallies.
TEST_F(ServeTest, KilledDuringRealtimeMatchesKeepsEveryRallyAWatcherSawEnd) {
  const fs::path db = dir_ / "killed.db";
  start({"--port", "0", "--db", db.string(), "--web", "", "--threads", "2"});
  auto [port, token] = wait_for_port_and_token();
  ASSERT_NE(port, 0);

  Watcher watcher(port);
  watcher.send({{"type", "subscribe"}, {"match", "all"}});
  const auto subscribed = watcher.read();
  ASSERT_TRUE(subscribed && (*subscribed)["type"] == "subscribed") << (subscribed ? subscribed->dump() : "");

  std::vector<std::int64_t> ids;
  for (int seed : {11, 12}) {
    const auto created = http_request(
        port, bhttp::verb::post, "/api/matches",
        json{{"strategy", "corner"}, {"opponent", "intermediate"}, {"best_of", 7}, {"seed", seed},
             {"pace", "realtime"}}.dump(),
        {{"Authorization", "Bearer " + token}});
    ASSERT_EQ(created.result_int(), 201u) << created.body();
    ids.push_back(json::parse(created.body())["id"].get<std::int64_t>());
  }

  // What the watcher saw: per match and rally, the strikes planned; per match, the points.
  struct Point {
    int rally;
    std::string winner;
    json score;
    int strikes;
  };
  std::map<std::pair<std::int64_t, int>, int> strikes;  // (match, rally) → strikes planned
  std::map<std::int64_t, std::vector<Point>> points;
  const auto enough = [&] {
    for (auto id : ids) {
      if (points[id].size() < 3) return false;
    }
    return true;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(150);
  while (!enough()) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "too few rallies were played";
    const auto m = watcher.read();
    ASSERT_TRUE(m) << "the watcher lost the server; " << read_file(err_);
    const std::string type = (*m)["type"];
    if (!m->contains("match") || !(*m)["match"].is_number_integer()) continue;
    const auto id = (*m)["match"].get<std::int64_t>();
    ASSERT_NE(type, "match_over") << "a best-of-7 realtime match ended before the kill: " << m->dump();
    if (type == "strike_planned") ++strikes[{id, (*m)["payload"]["rally"].get<int>()}];
    if (type == "point") {
      const json& p = (*m)["payload"];
      const int rally = p["rally"].get<int>();
      points[id].push_back({rally, p["winner"], p["score"], strikes[{id, rally}]});
    }
  }
  // Killed just after the last point was announced: the other match is somewhere in a rally.
  ASSERT_EQ(kill(pid_, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid_, &status, 0), pid_);
  pid_ = -1;
  ASSERT_TRUE(WIFSIGNALED(status)) << "the server was not killed: status " << status;

  std::map<std::int64_t, int> rallies_in_file;
  {
    SQLite::Database check(db.string(), SQLite::OPEN_READONLY);
    EXPECT_EQ(check.execAndGet("PRAGMA integrity_check").getString(), "ok");
    EXPECT_EQ(check.execAndGet("SELECT COUNT(*) FROM pragma_foreign_key_check").getInt(), 0)
        << "rows refer to missing parents";
    for (auto id : ids) {
      SQLite::Statement status_row(check, "SELECT status FROM matches WHERE id = ?");
      status_row.bind(1, static_cast<std::int64_t>(id));
      ASSERT_TRUE(status_row.executeStep());
      EXPECT_EQ(status_row.getColumn(0).getString(), "running");  // until the restart
      SQLite::Statement rally(check,
                              "SELECT r.winner, r.score_robot, r.score_opponent, "
                              "(SELECT COUNT(*) FROM strikes s WHERE s.rally_id = r.id) "
                              "FROM rallies r WHERE r.match_id = ? AND r.idx = ?");
      for (const Point& p : points[id]) {
        rally.reset();
        rally.bind(1, static_cast<std::int64_t>(id));
        rally.bind(2, p.rally);
        ASSERT_TRUE(rally.executeStep()) << "match " << id << " rally " << p.rally
                                         << " was announced but is not in the file";
        EXPECT_EQ(rally.getColumn(0).getString(), p.winner);
        EXPECT_EQ(json::array({rally.getColumn(1).getInt(), rally.getColumn(2).getInt()}), p.score);
        EXPECT_EQ(rally.getColumn(3).getInt(), p.strikes) << "match " << id << " rally " << p.rally;
      }
      SQLite::Statement count(check, "SELECT COUNT(*), COALESCE(MAX(idx), -1) FROM rallies WHERE match_id = ?");
      count.bind(1, static_cast<std::int64_t>(id));
      ASSERT_TRUE(count.executeStep());
      const int n = count.getColumn(0).getInt();
      EXPECT_EQ(count.getColumn(1).getInt(), n - 1) << "the rallies are not 0 … n-1";
      // At most the rally being announced at the kill is in the file and not yet seen.
      EXPECT_GE(n, static_cast<int>(points[id].size()));
      EXPECT_LE(n, static_cast<int>(points[id].size()) + 1);
      rallies_in_file[id] = n;
    }
  }

  // The restart: both matches aborted, their rallies served.
  start({"--port", "0", "--db", db.string(), "--web", "", "--threads", "2"});
  std::tie(port, token) = wait_for_port_and_token();
  ASSERT_NE(port, 0);
  for (auto id : ids) {
    const auto got = http_request(port, bhttp::verb::get, "/api/matches/" + std::to_string(id));
    ASSERT_EQ(got.result_int(), 200u) << got.body();
    EXPECT_EQ(json::parse(got.body())["status"], "aborted");
    const auto rallies = http_request(port, bhttp::verb::get, "/api/matches/" + std::to_string(id) +
                                                                  "/rallies?page_size=200");
    ASSERT_EQ(rallies.result_int(), 200u) << rallies.body();
    EXPECT_EQ(json::parse(rallies.body())["rallies"].size(),
              static_cast<std::size_t>(rallies_in_file[id]));
  }
  EXPECT_NE(read_file(err_).find("2 match(es) or session(s) left running"), std::string::npos)
      << "the restart does not say it marked matches aborted: " << read_file(err_);
  ASSERT_EQ(kill(pid_, SIGTERM), 0);
  EXPECT_EQ(wait_exit(std::chrono::seconds(30)), 0) << read_file(err_);
}

}  // namespace
}  // namespace pingpong::testing
