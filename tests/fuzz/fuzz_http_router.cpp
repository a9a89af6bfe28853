// The HTTP router (server/http/router.hpp) over a real store: any method, target, headers and
// body give a well-formed answer and never a crash. The first byte picks the method, then the
// target up to a newline, then the body. Writes need a token the fuzzer cannot know, so no
// match is started; POST /api/plan and /api/simulate are left to their decoders' targets (a
// valid plan request may ask for seconds of planning). CORS is on for one origin, which bit 0x40
// of the first byte sends as Origin: a HEAD answer has no body, and no answer wildcards the
// origin, allows credentials or allows an origin that was not sent.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "server/app/context.hpp"
#include "server/http/router.hpp"
#include "server/service/settings.hpp"
#include "server/store/store.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace fs = std::filesystem;

namespace {

struct Server {
  fs::path dir;
  std::unique_ptr<pingpong::store::Store> store;
  std::unique_ptr<pingpong::service::Settings> settings;
  pingpong::AppContext ctx;
  Server() {
    dir = fs::temp_directory_path() / ("pingpong-fuzz-router-" + std::to_string(::getpid()));
    fs::create_directories(dir / "web");
    std::ofstream(dir / "web" / "index.html") << "<!doctype html>";
    store = pingpong::store::Store::open(dir / "fuzz.db");
    settings = std::make_unique<pingpong::service::Settings>(store.get());
    ctx.store = store.get();
    ctx.settings = settings.get();
    ctx.coach_token = "an-unguessable-token-f9b2c1d0e8a7";
    ctx.web_root = dir / "web";
    ctx.cors_origins = {"https://coach.example"};
  }
  ~Server() {
    store.reset();
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  namespace bhttp = boost::beast::http;
  static Server server;
  if (size == 0) return 0;
  static const bhttp::verb kMethods[] = {bhttp::verb::get,     bhttp::verb::head,
                                         bhttp::verb::post,    bhttp::verb::put,
                                         bhttp::verb::delete_, bhttp::verb::patch,
                                         bhttp::verb::options};
  const bhttp::verb method = kMethods[data[0] % 7];
  const std::string rest(fuzz::as_text(data + 1, size - 1));
  const auto nl = rest.find('\n');
  std::string target = rest.substr(0, nl);
  const std::string body = nl == std::string::npos ? "" : rest.substr(nl + 1);
  if (target.empty() || target[0] != '/') target.insert(0, "/");
  const std::string path = target.substr(0, target.find('?'));
  if (method == bhttp::verb::post && (path.rfind("/api/plan", 0) == 0 ||
                                      path.rfind("/api/simulate", 0) == 0)) {
    return 0;
  }
  http::Request req;
  req.method(method);
  req.target(target);
  req.version(11);
  req.body() = body;
  if (data[0] & 0x80) req.set(bhttp::field::authorization, "Bearer wrong-token");
  if (data[0] & 0x40) {
    req.set(bhttp::field::origin, "https://coach.example");
    req.set(bhttp::field::access_control_request_method, "POST");
  }
  req.prepare_payload();
  const http::Response res = http::handle(req, server.ctx);
  const unsigned status = res.result_int();
  if (status < 200 || status > 599) std::abort();
  // Every error is problem+json with a status that matches.
  if (status >= 400 && path.rfind("/api/", 0) == 0) {
    if (res[bhttp::field::content_type] != "application/problem+json") std::abort();
    if (method != bhttp::verb::head) {
      const auto problem = nlohmann::json::parse(res.body(), nullptr, false);
      if (problem.is_discarded() || !problem.contains("status") ||
          problem["status"] != static_cast<int>(status)) {
        std::abort();
      }
    }
  }
  if (method == bhttp::verb::head && !res.body().empty()) std::abort();
  if (res[bhttp::field::access_control_allow_origin] == "*") std::abort();
  if (res.find(bhttp::field::access_control_allow_credentials) != res.end()) std::abort();
  if (!(data[0] & 0x40) && res.find(bhttp::field::access_control_allow_origin) != res.end()) {
    std::abort();
  }
  // Nothing is written without the coach token.
  if ((method == bhttp::verb::put || method == bhttp::verb::post ||
       method == bhttp::verb::delete_ || method == bhttp::verb::patch) &&
      status >= 200 && status < 300) {
    std::abort();
  }
  return 0;
}
