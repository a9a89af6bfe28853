// A closed-loop HTTP load generator on Boost.Beast (the wrk figures' cross-check): C keep-alive
// connections on one thread each send POST /api/plan (examples/case1_plan.json, paper preset)
// back to back for S seconds; prints requests per second and latency percentiles, and counts
// every answer that is not 200. Usage:
//   load_bench --port P [--connections 8] [--seconds 10] [--body FILE] [--target /api/plan]
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace beast = boost::beast;
namespace bhttp = beast::http;
using Clock = std::chrono::steady_clock;

struct Worker {
  std::vector<double> latencies_us;
  long errors = 0;
};

void run_connection(unsigned short port, const std::string& target, const std::string& body,
                    Clock::time_point end, Worker* out) {
  boost::asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  beast::error_code ec;
  stream.connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port),
                 ec);
  if (ec) {
    ++out->errors;
    return;
  }
  stream.socket().set_option(boost::asio::ip::tcp::no_delay(true), ec);
  bhttp::request<bhttp::string_body> req{bhttp::verb::post, target, 11};
  req.set(bhttp::field::host, "127.0.0.1");
  req.set(bhttp::field::content_type, "application/json");
  req.keep_alive(true);
  req.body() = body;
  req.prepare_payload();
  beast::flat_buffer buffer;
  while (Clock::now() < end) {
    const auto t0 = Clock::now();
    bhttp::write(stream, req, ec);
    bhttp::response<bhttp::string_body> res;
    if (!ec) bhttp::read(stream, buffer, res, ec);
    if (ec) {
      ++out->errors;
      return;
    }
    out->latencies_us.push_back(
        std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    if (res.result() != bhttp::status::ok) ++out->errors;
  }
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int main(int argc, char** argv) {
  unsigned short port = 0;
  int connections = 8;
  double seconds = 10;
  std::string target = "/api/plan";
  std::string body_file = PINGPONG_EXAMPLES_DIR "/case1_plan.json";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const std::string v = argv[i + 1];
    if (a == "--port") port = static_cast<unsigned short>(std::stoi(v));
    else if (a == "--connections") connections = std::stoi(v);
    else if (a == "--seconds") seconds = std::stod(v);
    else if (a == "--target") target = v;
    else if (a == "--body") body_file = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (port == 0 || connections < 1 || seconds <= 0) {
    std::fprintf(stderr, "usage: load_bench --port P [--connections C] [--seconds S] "
                         "[--body FILE] [--target PATH]\n");
    return 2;
  }
  const std::string body = read_all(body_file);
  std::vector<Worker> workers(static_cast<std::size_t>(connections));
  std::vector<std::thread> threads;
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(seconds));
  for (auto& w : workers) threads.emplace_back(run_connection, port, target, body, end, &w);
  for (auto& t : threads) t.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  std::vector<double> all;
  long errors = 0;
  for (const auto& w : workers) {
    all.insert(all.end(), w.latencies_us.begin(), w.latencies_us.end());
    errors += w.errors;
  }
  std::sort(all.begin(), all.end());
  auto pct = [&](double p) {
    if (all.empty()) return 0.0;
    const auto i = static_cast<std::size_t>(p / 100.0 * static_cast<double>(all.size() - 1));
    return all[i] / 1000.0;
  };
  std::printf("%s: %d connections, %.1f s: %zu answers, %ld errors\n", target.c_str(),
              connections, elapsed, all.size(), errors);
  std::printf("requests/s %.0f; latency p50 %.3f ms, p90 %.3f ms, p99 %.3f ms, p99.9 %.3f ms, "
              "max %.3f ms\n",
              static_cast<double>(all.size()) / elapsed, pct(50), pct(90), pct(99), pct(99.9),
              all.empty() ? 0.0 : all.back() / 1000.0);
  return errors == 0 ? 0 : 1;
}
