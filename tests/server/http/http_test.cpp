// The HTTP server in process, on an ephemeral loopback port, through real Beast clients: every
// endpoint's answers and errors, the coach token, the limits, static files and path traversal.
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <thread>

#include <boost/beast/websocket.hpp>
#include <gtest/gtest.h>

#include "server/api/robot_api.hpp"
#include "server/http/router.hpp"
#include "server/http/static_files.hpp"
#include "tests/server/http/server_fixture.hpp"

namespace pingpong::testing {
namespace {

using nlohmann::json;
using bhttp::verb;

std::string example(const std::string& name) {
  return read_file(fs::path(PINGPONG_EXAMPLES_DIR) / name);
}

class HttpTest : public ServerFixture {
 protected:
  // Polls GET target until its "status" is not "running" (or the time is up).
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
};

// ---------------------------------------------------------------- health, OpenAPI

TEST_F(HttpTest, HealthAnswersOk) {
  const auto res = get("/api/health");
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  EXPECT_EQ(res[bhttp::field::content_type], "application/json");
  const json h = body_of(res);
  EXPECT_EQ(h["status"], "ok");
  EXPECT_EQ(h["database"], "ok");
  EXPECT_EQ(h["version"], ctx_.version);
  EXPECT_GE(h["uptime"].get<double>(), 0.0);
  EXPECT_EQ(h["matches_running"], 0);
  EXPECT_TRUE(is_problem(get("/api/health?verbose=1"), 400, "verbose"));
}

// A store failure a retry would repeat is the server's 500, not a 503 "retry": here the SQLite
// file is removed, so a read cannot open it. (A database that cannot be reached for now,
// StoreUnavailable, is a 503 with Retry-After: two_servers_test's restart case.)
TEST_F(HttpTest, AStoreFailureThatARetryWouldRepeatIs500NotUnavailable) {
  for (const char* f : {"test.db", "test.db-wal", "test.db-shm"}) fs::remove(dir_ / f);
  const auto res = get("/api/matches");
  EXPECT_TRUE(is_problem(res, 500, "")) << res.body();
  EXPECT_EQ(res[bhttp::field::content_type], "application/problem+json");
  EXPECT_EQ(res.count(bhttp::field::retry_after), 0u);
  const json p = body_of(res);
  EXPECT_EQ(p["status"], 500);
  EXPECT_EQ(p["detail"], "the database failed (logged by the server)");
  EXPECT_EQ(res.body().find("test.db"), std::string::npos) << "the file's name sent to a client";
}

std::set<std::string> router_endpoints() {
  std::set<std::string> out;
  for (const auto& r : http::routes()) {
    out.insert(std::string(bhttp::to_string(r.method)) + " " + r.pattern);
  }
  return out;
}

TEST_F(HttpTest, OpenApiListsExactlyTheRoutersEndpoints) {
  const auto res = get("/api/openapi.json");
  ASSERT_EQ(res.result_int(), 200u);
  const json doc = body_of(res);
  EXPECT_EQ(doc["openapi"], "3.1.0");
  std::set<std::string> documented;
  for (const auto& [path, ops] : doc["paths"].items()) {
    for (const auto& [method, op] : ops.items()) {
      std::string m = method;
      for (char& c : m) c = static_cast<char>(std::toupper(c));
      documented.insert(m + " " + path);
      // Every $ref names a schema that is there.
      const std::string text = op.dump();
      const std::regex ref("#/components/schemas/([A-Za-z0-9]+)");
      for (auto it = std::sregex_iterator(text.begin(), text.end(), ref);
           it != std::sregex_iterator(); ++it) {
        EXPECT_TRUE(doc["components"]["schemas"].contains((*it)[1].str()))
            << m << " " << path << " refers to a missing schema " << (*it)[1];
      }
      EXPECT_TRUE(op.contains("responses")) << m << " " << path;
    }
  }
  EXPECT_EQ(documented, router_endpoints());
  EXPECT_EQ(documented.size(), http::routes().size());
}

TEST_F(HttpTest, DocsApiTableNamesTheRoutersEndpoints) {
  const char* src = std::getenv("PINGPONG_SOURCE_DIR");  // set by ctest
  if (src == nullptr) src = PINGPONG_SOURCE_DIR;
  std::ifstream in(fs::path(src) / "docs" / "api.md");
  ASSERT_TRUE(in);
  std::set<std::string> documented;
  const std::regex row(R"(^\| `(GET|POST|PUT|DELETE) (/api/[^`]*)`)");
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, row)) documented.insert(m[1].str() + " " + m[2].str());
  }
  EXPECT_EQ(documented, router_endpoints());
}

// ---------------------------------------------------------------- plan and simulate

TEST_F(HttpTest, PlanAnswersAsTheCli) {
  const std::string request = example("case1_plan.json");
  const auto res = http_request(port_, verb::post, "/api/plan", request);  // no token: allowed
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  EXPECT_EQ(res[bhttp::field::content_type], "application/json");
  json http_answer = body_of(res);
  const Result cli = run({"plan"}, request);
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  json cli_answer = json::parse(cli.out);
  ASSERT_TRUE(http_answer.contains("elapsed_us"));
  http_answer.erase("elapsed_us");
  cli_answer.erase("elapsed_us");
  EXPECT_EQ(http_answer, cli_answer);
  EXPECT_TRUE(http_answer["feasible"].get<bool>());
}

TEST_F(HttpTest, SimulateAnswersAsTheCli) {
  const std::string request = example("case1_ball.json");
  const auto res = http_request(port_, verb::post, "/api/simulate", request);
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  const Result cli = run({"simulate"}, request);
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  // Bit for bit: the same printer.
  EXPECT_EQ(res.body() + "\n", cli.out);
}

// GET /api/robots, and POST /api/plan's "robot" (issue 15).
TEST_F(HttpTest, RobotsAreListedAndThePlanTakesOne) {
  const auto res = get("/api/robots");
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  const json list = body_of(res);
  EXPECT_EQ(list, json::parse(api::dump_json(api::encode_robot_list())));
  ASSERT_EQ(list["robots"].size(), 2u);
  EXPECT_EQ(list["robots"][1]["name"], "wrist");
  EXPECT_EQ(list["defaults"]["match"], "wrist");
  EXPECT_TRUE(is_problem(get("/api/robots?name=wrist"), 400, "name"));

  json request = json::parse(example("case1_plan.json"));
  request["robot"] = "wrist";
  const auto wrist = http_request(port_, verb::post, "/api/plan", request.dump());
  ASSERT_EQ(wrist.result_int(), 200u) << wrist.body();
  const json answer = body_of(wrist);
  EXPECT_EQ(answer["robot"], "wrist");
  EXPECT_EQ(answer["strike"]["racket_angles"].size(), 2u);
  EXPECT_EQ(answer["strike"]["racket_normal"].size(), 3u);
  request["robot"] = {{"base", "wrist"}, {"wrist", {{"yaw", {{"limit", 2}}}}}};
  EXPECT_TRUE(is_problem(http_request(port_, verb::post, "/api/plan", request.dump()), 400,
                         "robot.wrist.yaw.limit"));
}

TEST_F(HttpTest, PlanErrorsAreProblemsNamingTheField) {
  auto plan = [this](const std::string& body) {
    return http_request(port_, verb::post, "/api/plan", body);
  };
  EXPECT_TRUE(is_problem(plan("{\"ball\": "), 400, "request"));           // malformed
  EXPECT_TRUE(is_problem(plan(""), 400, "request"));                      // empty body
  EXPECT_TRUE(is_problem(plan("[1, 2]"), 400));                           // not an object
  EXPECT_TRUE(is_problem(plan(R"({"target": [0, 1]})"), 400, "ball"));    // missing
  EXPECT_TRUE(is_problem(
      plan(R"({"ball": {"position": [0, -0.4, 0], "velocity": "fast"}, "target": [0, 1]})"),
      400, "ball.velocity"));                                             // wrong type
  EXPECT_TRUE(is_problem(
      plan(R"({"ball": {"position": [0, -0.4, 0], "velocity": [0, -5, 4]}, "target": [0, 1],
              "planner": {"swarm": 0}})"),
      400, "planner.swarm"));                                             // out of range
  EXPECT_TRUE(is_problem(
      plan(R"({"ball": {"position": [0, -0.4, 0], "velocity": [0, -5, 4]}, "target": [0, 1],
              "objectives": [{"quantity": "landing_speed", "weight": -1}]})"),
      400, "objectives[0].weight"));
  EXPECT_TRUE(is_problem(
      plan(R"({"ball": {"position": [0, -0.4, 0], "velocity": [0, -5, 4]}, "target": [0, 1],
              "colour": "red"})"),
      400, "colour"));                                                    // unknown member
  const auto res = plan("{\"ball\": ");
  const json p = body_of(res);
  EXPECT_EQ(p["type"], "/problems/bad-request");
  EXPECT_EQ(p["title"], "Bad Request");
  EXPECT_NE(p["detail"].get<std::string>().find("invalid JSON"), std::string::npos);
  EXPECT_TRUE(is_problem(
      http_request(port_, verb::post, "/api/simulate", R"({"ball": {"position": [0, 0, 0.1],
          "velocity": [0, 0, 0]}, "duration": -1})"),
      400, "duration"));
}

// ---------------------------------------------------------------- routing, auth

TEST_F(HttpTest, UnknownRoutesAndMethods) {
  EXPECT_TRUE(is_problem(get("/api/nothing"), 404));
  EXPECT_TRUE(is_problem(get("/api"), 404));
  EXPECT_TRUE(is_problem(get("/api/matches/1/nothing"), 404));
  const auto del = http_request(port_, verb::delete_, "/api/health");
  EXPECT_TRUE(is_problem(del, 405));
  EXPECT_EQ(del[bhttp::field::allow], "GET, HEAD");  // HEAD: every GET
  const auto get_plan = get("/api/plan");
  EXPECT_TRUE(is_problem(get_plan, 405));
  EXPECT_EQ(get_plan[bhttp::field::allow], "POST");
  const auto put_matches = put("/api/matches", "{}");
  EXPECT_TRUE(is_problem(put_matches, 405));
  EXPECT_EQ(put_matches[bhttp::field::allow], "POST, GET, HEAD");
  const auto post_static = post("/index.html", "{}");
  EXPECT_TRUE(is_problem(post_static, 405));
  EXPECT_TRUE(is_problem(get("/ws"), 426));  // not an upgrade
}

TEST_F(HttpTest, WritesNeedTheCoachToken) {
  const std::string objectives = R"({"objectives": []})";
  const auto none = http_request(port_, verb::put, "/api/objectives", objectives);
  EXPECT_TRUE(is_problem(none, 401));
  EXPECT_NE(none[bhttp::field::www_authenticate].find("Bearer"), std::string::npos);
  EXPECT_TRUE(is_problem(http_request(port_, verb::put, "/api/objectives", objectives,
                                      {{"Authorization", "Basic dXNlcjpwYXNz"}}),
                         401));
  EXPECT_TRUE(is_problem(http_request(port_, verb::put, "/api/objectives", objectives,
                                      {{"Authorization", "Bearer wrong-token"}}),
                         403));
  EXPECT_TRUE(is_problem(http_request(port_, verb::put, "/api/objectives", objectives,
                                      {{"Authorization", std::string("Bearer ") + kToken + "x"}}),
                         403));
  // Every write route refuses without a token, before looking at the body.
  for (const auto& r : http::routes()) {
    if (!r.write) continue;
    std::string target = std::regex_replace(r.pattern, std::regex("\\{id\\}"), "1");
    target = std::regex_replace(target, std::regex("\\{name\\}"), "corner");
    EXPECT_TRUE(is_problem(http_request(port_, r.method, target, "not json"), 401)) << target;
    EXPECT_TRUE(is_problem(http_request(port_, r.method, target, "not json",
                                        {{"Authorization", "Bearer nope"}}),
                           403))
        << target;
  }
  // The right token, any case of the scheme.
  const auto ok = http_request(port_, verb::put, "/api/objectives", objectives,
                               {{"Authorization", std::string("bearer ") + kToken}});
  EXPECT_EQ(ok.result_int(), 200u) << ok.body();
  // Reads and plan/simulate need none.
  EXPECT_EQ(get("/api/objectives").result_int(), 200u);
  EXPECT_EQ(get("/api/matches").result_int(), 200u);
}

// ---------------------------------------------------------------- limits

TEST_F(HttpTest, BodyOverOneMebibyteIs413) {
  std::string big(ctx_.limits.body_bytes + 1, ' ');
  big.front() = '{';
  big.back() = '}';
  EXPECT_TRUE(is_problem(http_request(port_, verb::post, "/api/plan", big), 413));
  EXPECT_TRUE(is_problem(post("/api/matches", big), 413));
  // Exactly at the limit is read (and then judged on its content).
  std::string at_limit(ctx_.limits.body_bytes, ' ');
  at_limit.front() = '{';
  at_limit.back() = '}';
  EXPECT_TRUE(is_problem(http_request(port_, verb::post, "/api/plan", at_limit), 400, "ball"));
  // A chunked body that grows past the limit.
  HttpClient client(port_);
  std::string chunked = "POST /api/plan HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n";
  const std::string chunk(256 * 1024, 'a');
  for (int i = 0; i < 5; ++i) chunked += "40000\r\n" + chunk + "\r\n";
  chunked += "0\r\n\r\n";
  client.send_raw(chunked);
  EXPECT_TRUE(is_problem(client.receive(), 413));
  // The server is still fine.
  EXPECT_EQ(get("/api/health").result_int(), 200u);
}

// curl sends "Expect: 100-continue" before bodies over 1 KiB and waits (a second) for the interim
// answer; a body over the limit is refused at once, before the client sends it.
TEST_F(HttpTest, ExpectContinueIsAnsweredAndATooLargeBodyRefusedFirst) {
  const std::string request = example("case1_plan.json");
  HttpClient client(port_);
  client.send_raw("POST /api/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                  "Expect: 100-continue\r\nContent-Length: " + std::to_string(request.size()) +
                  "\r\n\r\n");
  const auto interim = client.receive(true);
  EXPECT_EQ(interim.result_int(), 100u);
  client.send_raw(request);
  const auto answer = client.receive();
  ASSERT_EQ(answer.result_int(), 200u) << answer.body();
  EXPECT_TRUE(body_of(answer)["feasible"].get<bool>());

  HttpClient big(port_);
  big.send_raw("POST /api/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
               "Expect: 100-continue\r\nContent-Length: " +
               std::to_string(ctx_.limits.body_bytes + 1) + "\r\n\r\n");
  EXPECT_TRUE(is_problem(big.receive(), 413));  // no 100 first, and no body sent
}

TEST_F(HttpTest, HeadersOverTheLimitAre431) {
  const std::string huge(ctx_.limits.header_bytes + 100, 'x');
  EXPECT_TRUE(is_problem(http_request(port_, verb::get, "/api/health", {}, {{"X-Big", huge}}),
                         431));
  EXPECT_EQ(http_request(port_, verb::get, "/api/health", {}, {{"X-Small", "y"}}).result_int(),
            200u);
}

TEST_F(HttpTest, MalformedHttpIs400AndClosed) {
  HttpClient client(port_);
  client.send_raw("THIS IS NOT HTTP\r\n\r\n");
  EXPECT_TRUE(is_problem(client.receive(), 400));
  EXPECT_TRUE(client.closed_by_server(std::chrono::seconds(6)));
}

TEST_F(HttpTest, KeepAliveThenIdleTimeoutCloses) {
  HttpClient client(port_);
  EXPECT_EQ(client.send(verb::get, "/api/health").result_int(), 200u);
  EXPECT_EQ(client.send(verb::get, "/api/strategies").result_int(), 200u);
  // Two pipelined requests answered in order.
  client.send_raw("GET /api/health HTTP/1.1\r\nHost: x\r\n\r\nGET /api/nope HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(client.receive().result_int(), 200u);
  EXPECT_EQ(client.receive().result_int(), 404u);
  // idle_timeout is 1 s in the fixture.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(client.closed_by_server(std::chrono::seconds(5)));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(4));
}

TEST_F(HttpTest, SlowRequestIsCutAtTheReadTimeout) {
  HttpClient client(port_);
  client.send_raw("GET /api/health HTTP/1.1\r\nHost: x\r\n");  // never finished
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(client.closed_by_server(std::chrono::seconds(6)));
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, std::chrono::milliseconds(1500));  // read_timeout is 2 s in the fixture
  EXPECT_LT(waited, std::chrono::seconds(5));
}

TEST_F(HttpTest, WebSocketUpgradeOnWsIsHandedOver) {
  namespace websocket = boost::beast::websocket;
  boost::asio::io_context ioc;
  websocket::stream<boost::beast::tcp_stream> ws(ioc);
  boost::beast::get_lowest_layer(ws).expires_after(std::chrono::seconds(30));
  boost::beast::get_lowest_layer(ws).connect(
      boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port_));
  ws.handshake("127.0.0.1", "/ws");
  ws.write(boost::asio::buffer(std::string(R"({"type": "subscribe", "match": "all"})")));
  boost::beast::flat_buffer buffer;
  ws.read(buffer);
  const json reply = json::parse(boost::beast::buffers_to_string(buffer.data()));
  EXPECT_EQ(reply["type"], "subscribed");
  ws.close(websocket::close_code::normal);
  // An upgrade elsewhere is an ordinary request.
  boost::asio::io_context ioc2;
  websocket::stream<boost::beast::tcp_stream> other(ioc2);
  boost::beast::get_lowest_layer(other).connect(
      boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port_));
  boost::beast::error_code ec;
  other.handshake("127.0.0.1", "/api/health", ec);
  EXPECT_TRUE(ec) << "only /ws upgrades";
}

// ---------------------------------------------------------------- static files

TEST_F(HttpTest, StaticFilesWithTheirTypes) {
  const auto index = get("/");
  ASSERT_EQ(index.result_int(), 200u);
  EXPECT_EQ(index[bhttp::field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ(index.body(), read_file(web_ / "index.html"));
  EXPECT_EQ(get("/?token=abc").body(), read_file(web_ / "index.html"));
  const auto js = get("/app.js");
  EXPECT_EQ(js[bhttp::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(js.body(), read_file(web_ / "app.js"));
  EXPECT_EQ(get("/style.css")[bhttp::field::content_type], "text/css; charset=utf-8");
  EXPECT_EQ(get("/sub/data.json")[bhttp::field::content_type], "application/json");
  EXPECT_EQ(get("/sub/").body(), "<p>sub</p>");
  EXPECT_EQ(get("/sub").body(), "<p>sub</p>");
  EXPECT_EQ(get("/%61pp.js").body(), read_file(web_ / "app.js"));  // escapes are decoded
  EXPECT_TRUE(is_problem(get("/missing.js"), 404));
  const auto head = http_request(port_, verb::head, "/app.js");
  EXPECT_EQ(head.result_int(), 200u);
  EXPECT_EQ(head[bhttp::field::content_length],
            std::to_string(read_file(web_ / "app.js").size()));
  EXPECT_EQ(http::mime_type("a.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(http::mime_type("a.svg"), "image/svg+xml");
  EXPECT_EQ(http::mime_type("a.PNG"), "image/png");
  EXPECT_EQ(http::mime_type("a.ico"), "image/x-icon");
  EXPECT_EQ(http::mime_type("a.txt"), "text/plain; charset=utf-8");
  EXPECT_EQ(http::mime_type("a.js.map"), "application/json");
  EXPECT_EQ(http::mime_type("a.woff2"), "font/woff2");
  EXPECT_EQ(http::mime_type("dir.d/noext"), "application/octet-stream");
}

TEST_F(HttpTest, TraversalNeverLeavesTheWebRoot) {
  const std::vector<std::string> attacks = {
      "/../secret.txt",          "/%2e%2e/secret.txt",        "/%2E%2E/secret.txt",
      "/..%2fsecret.txt",        "/%2e%2e%2fsecret.txt",      "/..%5csecret.txt",
      "/%5c..%5csecret.txt",     "/%252e%252e/secret.txt",    "/%252e%252e%252fsecret.txt",
      "/sub/../../secret.txt",   "/sub/%2e%2e/%2e%2e/secret.txt", "//secret.txt",
      "/%2f" + (dir_ / "secret.txt").string().substr(1),     "/" + (dir_ / "secret.txt").string(),
      "/link.txt",               "/sub/..",                   "/index.html%00.js",
      "/%00",                    "/.%2e/secret.txt",          "/sub/.%2e/.%2e/secret.txt",
      "/%c0%ae%c0%ae/secret.txt", "/%",                        "/%zz",
      "/./index.html",
  };
  for (const auto& target : attacks) {
    const auto res = get(target);
    EXPECT_NE(res.result_int(), 200u) << target;
    EXPECT_EQ(res.body().find(kSecret), std::string::npos) << target;
    EXPECT_TRUE(res.result_int() == 404u || res.result_int() == 400u) << target;
  }
  // Raw bytes a client library might tidy up.
  for (const std::string raw : {"GET /../secret.txt HTTP/1.1\r\nHost: x\r\n\r\n",
                                "GET ..\\secret.txt HTTP/1.1\r\nHost: x\r\n\r\n",
                                "GET /..\\secret.txt HTTP/1.1\r\nHost: x\r\n\r\n"}) {
    HttpClient client(port_);
    client.send_raw(raw);
    const auto res = client.receive();
    EXPECT_NE(res.result_int(), 200u) << raw;
    EXPECT_EQ(res.body().find(kSecret), std::string::npos) << raw;
  }
  // The resolver alone.
  EXPECT_EQ(http::resolve_static(web_, "/app.js"), fs::weakly_canonical(web_ / "app.js"));
  EXPECT_FALSE(http::resolve_static(web_, "/link.txt"));
  EXPECT_FALSE(http::resolve_static(web_, "/sub/%2e%2e/%2e%2e/secret.txt"));
  EXPECT_FALSE(http::resolve_static({}, "/app.js"));
}

TEST_F(HttpTest, NoWebRootIs404) {
  AppContext bare = ctx_;
  bare.web_root.clear();
  http::Request req{bhttp::verb::get, "/", 11};
  const auto res = http::handle(req, bare);
  EXPECT_TRUE(is_problem(res, 404));
  // The API is there all the same.
  req.target("/api/health");
  EXPECT_EQ(http::handle(req, bare).result_int(), 200u);
}

// ---------------------------------------------------------------- strategies, objectives

TEST_F(HttpTest, Strategies) {
  const auto list = get("/api/strategies");
  ASSERT_EQ(list.result_int(), 200u) << list.body();
  const json strategies = body_of(list)["strategies"];
  ASSERT_GE(strategies.size(), 3u);
  std::set<std::string> names;
  for (const auto& s : strategies) names.insert(s["name"]);
  EXPECT_TRUE(names.count("corner") && names.count("random") && names.count("spin-heavy"));

  const auto corner = get("/api/strategies/corner");
  ASSERT_EQ(corner.result_int(), 200u);
  const json c = body_of(corner);
  EXPECT_EQ(c["name"], "corner");
  ASSERT_FALSE(c["parameters"].empty());
  const json param = c["parameters"][0];
  for (const char* key : {"name", "description", "default", "min", "max", "unit"}) {
    EXPECT_TRUE(param.contains(key)) << key;
  }
  const std::string pname = param["name"];
  EXPECT_EQ(c["config"][pname], param["default"]);
  EXPECT_TRUE(is_problem(get("/api/strategies/nope"), 404));

  // A new value within range is kept, and read back.
  const double value = (param["min"].get<double>() + param["max"].get<double>()) / 2;
  const json body = {{"params", {{pname, value}}}};
  const auto put_res = put("/api/strategies/corner/config", body.dump());
  ASSERT_EQ(put_res.result_int(), 200u) << put_res.body();
  EXPECT_EQ(body_of(put_res)["config"][pname], value);
  EXPECT_EQ(body_of(get("/api/strategies/corner"))["config"][pname], value);
  EXPECT_EQ(store_->strategy_config("corner").value()[pname], value);

  const json too_big = {{"params", {{pname, param["max"].get<double>() + 1}}}};
  EXPECT_TRUE(is_problem(put("/api/strategies/corner/config", too_big.dump()), 400,
                         "params." + pname));
  EXPECT_TRUE(is_problem(put("/api/strategies/corner/config", R"({"params": {"bogus": 1}})"),
                         400, "params.bogus"));
  EXPECT_TRUE(is_problem(put("/api/strategies/corner/config", R"({"params": {)"), 400,
                         "request"));
  EXPECT_TRUE(is_problem(put("/api/strategies/nope/config", R"({"params": {}})"), 404));
}

TEST_F(HttpTest, Objectives) {
  const auto initial = get("/api/objectives");
  ASSERT_EQ(initial.result_int(), 200u);
  EXPECT_EQ(body_of(initial)["objectives"], json::array());
  const std::string body =
      R"({"objectives": [{"quantity": "spin", "goal": "max", "weight": 0.25}]})";
  const auto res = put("/api/objectives", body);
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  const json o = body_of(res);
  EXPECT_EQ(o["objectives"][0]["quantity"], "spin");
  EXPECT_EQ(o["objectives"][0]["weight"], 0.25);
  EXPECT_TRUE(o["updated_at"].is_string());
  EXPECT_EQ(body_of(get("/api/objectives"))["objectives"], o["objectives"]);

  EXPECT_TRUE(is_problem(
      put("/api/objectives", R"({"objectives": [{"quantity": "spin", "weight": 1000}]})"), 400,
      "objectives[0].weight"));
  EXPECT_TRUE(is_problem(
      put("/api/objectives", R"({"objectives": [{"quantity": "colour", "weight": 1}]})"), 400,
      "objectives[0].quantity"));
  EXPECT_TRUE(is_problem(put("/api/objectives", R"({"objectives": "spin"})"), 400, "objectives"));
  json many = {{"objectives", json::array()}};
  for (int i = 0; i < 17; ++i) many["objectives"].push_back({{"quantity", "spin"}, {"weight", 1}});
  EXPECT_TRUE(is_problem(put("/api/objectives", many.dump()), 400, "objectives"));
}

// ---------------------------------------------------------------- matches

TEST_F(HttpTest, MatchLifecycle) {
  const std::string request =
      R"({"strategy": "corner", "opponent": "beginner", "best_of": 1, "seed": 7, "pace": "fast"})";
  const auto created = post("/api/matches", request);
  ASSERT_EQ(created.result_int(), 201u) << created.body();
  const json m = body_of(created);
  ASSERT_TRUE(m["id"].is_number_integer());
  const std::string id = m["id"].dump();
  EXPECT_EQ(created[bhttp::field::location], "/api/matches/" + id);
  EXPECT_EQ(m["strategy"], "corner");
  EXPECT_EQ(m["seed"], 7);

  const json done = wait_until_over("/api/matches/" + id, std::chrono::seconds(120));
  EXPECT_EQ(done["status"], "finished");
  EXPECT_TRUE(done.contains("games_detail"));
  EXPECT_TRUE(done["winner"] == "robot" || done["winner"] == "opponent");

  const auto list = get("/api/matches?status=finished&strategy=corner");
  ASSERT_EQ(list.result_int(), 200u) << list.body();
  const json l = body_of(list);
  ASSERT_EQ(l["matches"].size(), 1u);
  EXPECT_EQ(l["matches"][0]["id"], m["id"]);
  EXPECT_TRUE(l["next_page_token"].is_null());
  EXPECT_EQ(body_of(get("/api/matches?status=running"))["matches"].size(), 0u);

  const auto rallies = get("/api/matches/" + id + "/rallies?page_size=2");
  ASSERT_EQ(rallies.result_int(), 200u) << rallies.body();
  const json r = body_of(rallies);
  ASSERT_EQ(r["rallies"].size(), 2u);
  EXPECT_EQ(r["rallies"][0]["index"], 0);
  ASSERT_TRUE(r["next_page_token"].is_string());
  const json next = body_of(get("/api/matches/" + id + "/rallies?page_size=2&page_token=" +
                                r["next_page_token"].get<std::string>()));
  EXPECT_EQ(next["rallies"][0]["index"], 2);

  EXPECT_TRUE(is_problem(post("/api/matches/" + id + "/stop", ""), 409));

  const auto stats = get("/api/stats");
  ASSERT_EQ(stats.result_int(), 200u) << stats.body();
  const json s = body_of(stats);
  ASSERT_EQ(s["by_strategy"].size(), 1u);
  EXPECT_EQ(s["by_strategy"][0]["key"], "corner");
  EXPECT_EQ(s["by_strategy"][0]["matches"], 1);
  EXPECT_EQ(s["by_opponent"][0]["key"], "beginner");
  const json by = body_of(get("/api/stats?by=strategy"));
  EXPECT_TRUE(by.contains("by_strategy"));
  EXPECT_FALSE(by.contains("by_opponent"));
  EXPECT_TRUE(is_problem(get("/api/stats?by=colour"), 400, "by"));
}

TEST_F(HttpTest, StopARunningMatch) {
  const auto created = post("/api/matches",
                            R"({"strategy": "random", "opponent": "advanced", "best_of": 7,
                                "seed": 3, "pace": "realtime"})");
  ASSERT_EQ(created.result_int(), 201u) << created.body();
  const std::string id = body_of(created)["id"].dump();
  EXPECT_EQ(body_of(get("/api/health"))["matches_running"], 1);
  EXPECT_EQ(body_of(get("/api/matches/" + id))["status"], "running");
  const auto stopped = post("/api/matches/" + id + "/stop", "");
  ASSERT_EQ(stopped.result_int(), 200u) << stopped.body();
  EXPECT_EQ(body_of(stopped)["status"], "stopped");
  EXPECT_EQ(body_of(get("/api/matches/" + id))["status"], "stopped");
  EXPECT_TRUE(is_problem(post("/api/matches/" + id + "/stop", ""), 409));
}

TEST_F(HttpTest, MatchRequestErrors) {
  auto start = [this](const std::string& body) { return post("/api/matches", body); };
  EXPECT_TRUE(is_problem(start(R"({"strategy": "nope", "opponent": "beginner"})"), 400,
                         "strategy"));
  EXPECT_TRUE(is_problem(start(R"({"strategy": "corner", "opponent": "grandmaster"})"), 400,
                         "opponent"));
  EXPECT_TRUE(is_problem(start(R"({"opponent": "beginner"})"), 400, "strategy"));
  EXPECT_TRUE(is_problem(start(R"({"strategy": "corner"})"), 400, "opponent"));
  EXPECT_TRUE(is_problem(start(R"({"strategy": "corner", "opponent": "beginner", "best_of": 4})"),
                         400, "best_of"));
  EXPECT_TRUE(is_problem(
      start(R"({"strategy": "corner", "opponent": "beginner", "best_of": "five"})"), 400,
      "best_of"));
  EXPECT_TRUE(is_problem(start(R"({"strategy": "corner", "opponent": "beginner", "seed": -1})"),
                         400, "seed"));
  EXPECT_TRUE(is_problem(
      start(R"({"strategy": "corner", "opponent": "beginner", "pace": "slow"})"), 400, "pace"));
  EXPECT_TRUE(is_problem(start("{"), 400, "request"));
  EXPECT_TRUE(is_problem(get("/api/matches/999"), 404));
  EXPECT_TRUE(is_problem(get("/api/matches/abc"), 404));
  EXPECT_TRUE(is_problem(get("/api/matches/-1"), 404));
  EXPECT_TRUE(is_problem(get("/api/matches/999/rallies"), 404));
  EXPECT_TRUE(is_problem(post("/api/matches/999/stop", ""), 404));
  EXPECT_TRUE(is_problem(get("/api/matches?page_size=0"), 400, "page_size"));
  EXPECT_TRUE(is_problem(get("/api/matches?page_size=201"), 400, "page_size"));
  EXPECT_TRUE(is_problem(get("/api/matches?page_token=garbage"), 400, "page_token"));
  EXPECT_TRUE(is_problem(get("/api/matches?colour=red"), 400, "colour"));
  EXPECT_TRUE(is_problem(get("/api/matches?from=yesterday"), 400, "from"));
  EXPECT_TRUE(is_problem(get("/api/matches?status=%zz"), 400));
}

// ---------------------------------------------------------------- training sessions

TEST_F(HttpTest, TrainingSession) {
  const json request = {{"drill", json::parse(example("drill_forehand_backhand.json"))},
                        {"strategy", "corner"},
                        {"seed", 5}};
  const auto created = post("/api/training-sessions", request.dump());
  ASSERT_EQ(created.result_int(), 201u) << created.body();
  const json t = body_of(created);
  const std::string id = t["id"].dump();
  EXPECT_EQ(created[bhttp::field::location], "/api/training-sessions/" + id);
  const json done = wait_until_over("/api/training-sessions/" + id, std::chrono::seconds(120));
  EXPECT_EQ(done["status"], "finished");
  EXPECT_EQ(done["fed"], 10);
  EXPECT_EQ(done["balls"].size(), 10u);
  const json list = body_of(get("/api/training-sessions"));
  ASSERT_EQ(list["training_sessions"].size(), 1u);
  EXPECT_FALSE(list["training_sessions"][0].contains("balls"));

  EXPECT_TRUE(is_problem(post("/api/training-sessions", R"({"strategy": "corner"})"), 400,
                         "drill"));
  EXPECT_TRUE(is_problem(
      post("/api/training-sessions",
           json{{"drill", json::parse(example("drill_forehand_backhand.json"))},
                {"strategy", "nope"}}
               .dump()),
      400, "strategy"));
  EXPECT_TRUE(is_problem(get("/api/training-sessions/12345"), 404));
  EXPECT_TRUE(is_problem(get("/api/training-sessions?page_size=x"), 400, "page_size"));
}

}  // namespace
}  // namespace pingpong::testing
