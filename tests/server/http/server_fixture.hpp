// An in-process server for the tests: a store in a temporary folder, the settings, services and
// hub, a web root with a few files (and a secret file beside it, outside), the listener on an
// ephemeral loopback port and two I/O threads.
#pragma once

#include <boost/asio/io_context.hpp>

#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/app/context.hpp"
#include "server/http/listener.hpp"
#include "server/service/match_service.hpp"
#include "server/service/settings.hpp"
#include "server/service/training_service.hpp"
#include "server/store/store.hpp"
#include "server/hub/hub.hpp"
#include "tests/server/http/http_client.hpp"
#include "tests/support/cli_fixture.hpp"

namespace pingpong::testing {

inline constexpr const char* kToken = "test-coach-token";
inline constexpr const char* kSecret = "TOP-SECRET-OUTSIDE-WEB-ROOT";

class ServerFixture : public CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    web_ = dir_ / "web";
    fs::create_directories(web_ / "sub");
    file("secret.txt", kSecret);
    write_file(web_ / "index.html", "<!doctype html><title>dashboard</title>");
    write_file(web_ / "app.js", "export const x = 1;\n");
    write_file(web_ / "style.css", "body { margin: 0 }\n");
    write_file(web_ / "sub" / "data.json", "{\"a\": 1}");
    write_file(web_ / "sub" / "index.html", "<p>sub</p>");
    fs::create_symlink(dir_ / "secret.txt", web_ / "link.txt");

    store_ = store::Store::open(dir_ / "test.db");
    settings_ = std::make_unique<service::Settings>(store_.get());
    service::MatchServiceOptions options;
    options.workers = 2;
    options.time_scale = 0.05;  // realtime matches at 20× speed
    options.rally_pause = 0.05;
    matches_ = std::make_unique<service::MatchService>(*store_, *settings_, &hub_, options);
    training_ = std::make_unique<service::TrainingService>(*store_, *settings_);
    ctx_.store = store_.get();
    ctx_.settings = settings_.get();
    ctx_.matches = matches_.get();
    ctx_.training = training_.get();
    ctx_.hub = &hub_;
    ctx_.coach_token = kToken;
    ctx_.web_root = web_;
    ctx_.limits.read_timeout = std::chrono::seconds(2);
    ctx_.limits.idle_timeout = std::chrono::seconds(1);
    listener_ = std::make_shared<http::Listener>(
        ioc_, ctx_,
        boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0));
    port_ = listener_->local_endpoint().port();
    listener_->run();
    for (int i = 0; i < 2; ++i) threads_.emplace_back([this] { ioc_.run(); });
  }

  void TearDown() override {
    listener_->stop();
    matches_->stop_all_and_wait();
    training_->stop_all_and_wait();
    ioc_.stop();
    for (auto& t : threads_) t.join();
    training_.reset();
    matches_.reset();
    settings_.reset();
    store_.reset();
    CliFixture::TearDown();
  }

  HttpResponse get(const std::string& target) {
    return http_request(port_, bhttp::verb::get, target);
  }
  HttpResponse post(const std::string& target, const std::string& body, bool token = true) {
    return http_request(port_, bhttp::verb::post, target, body, token ? auth() : Headers{});
  }
  HttpResponse put(const std::string& target, const std::string& body, bool token = true) {
    return http_request(port_, bhttp::verb::put, target, body, token ? auth() : Headers{});
  }
  static Headers auth() { return {{"Authorization", std::string("Bearer ") + kToken}}; }

  static nlohmann::json body_of(const HttpResponse& res) {
    return nlohmann::json::parse(res.body());
  }

  fs::path web_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<service::Settings> settings_;
  hub::Hub hub_;
  std::unique_ptr<service::MatchService> matches_;
  std::unique_ptr<service::TrainingService> training_;
  AppContext ctx_;
  boost::asio::io_context ioc_{2};
  std::shared_ptr<http::Listener> listener_;
  std::vector<std::thread> threads_;
  unsigned short port_ = 0;
};

// A problem+json answer with this status (and field, when given).
inline ::testing::AssertionResult is_problem(const HttpResponse& res, int status,
                                             const std::string& field = {}) {
  if (static_cast<int>(res.result_int()) != status) {
    return ::testing::AssertionFailure()
           << "status " << res.result_int() << ", expected " << status << ": " << res.body();
  }
  if (res[bhttp::field::content_type] != "application/problem+json") {
    return ::testing::AssertionFailure() << "content type " << res[bhttp::field::content_type];
  }
  nlohmann::json p;
  try {
    p = nlohmann::json::parse(res.body());
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "body is not JSON: " << res.body();
  }
  if (!p.contains("type") || !p.contains("title") || !p.contains("detail") ||
      p.value("status", 0) != status || !p["detail"].is_string() ||
      p["detail"].get<std::string>().empty()) {
    return ::testing::AssertionFailure() << "not a problem document: " << res.body();
  }
  if (!field.empty() && p.value("field", std::string()) != field) {
    return ::testing::AssertionFailure()
           << "field " << p.value("field", std::string("(none)")) << ", expected " << field
           << ": " << res.body();
  }
  return ::testing::AssertionSuccess();
}

}  // namespace pingpong::testing
