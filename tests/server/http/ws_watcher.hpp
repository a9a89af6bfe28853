// A WebSocket client for tests that talk to a `pingpong serve` child (serve_test,
// two_servers_test).
#pragma once

#include <boost/asio/ip/address.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <optional>

#include <nlohmann/json.hpp>

namespace pingpong::testing {

// A WebSocket client whose reads give up after 30 s (a hung server fails the test instead of
// hanging it: an asynchronous read run for a bounded time, since SO_RCVTIMEO does not end Asio's
// blocking reads).
class Watcher {
 public:
  explicit Watcher(unsigned short port) : ws_(ioc_) {
    ws_.next_layer().connect({boost::asio::ip::make_address("127.0.0.1"), port});
    ws_.handshake("127.0.0.1", "/ws");
    ws_.text(true);
  }
  void send(const nlohmann::json& message) { ws_.write(boost::asio::buffer(message.dump())); }
  // The next message (nullopt: none within `limit`, or the connection closed).
  std::optional<nlohmann::json> read(std::chrono::milliseconds limit = std::chrono::seconds(30)) {
    boost::beast::flat_buffer buffer;
    boost::beast::error_code result;
    bool done = false;
    ws_.async_read(buffer, [&](boost::beast::error_code ec, std::size_t) {
      result = ec;
      done = true;
    });
    ioc_.restart();
    ioc_.run_for(limit);
    if (!done) {
      boost::beast::error_code ignored;
      ws_.next_layer().cancel(ignored);
      ioc_.restart();
      ioc_.run();
      return std::nullopt;
    }
    if (result) return std::nullopt;
    return nlohmann::json::parse(boost::beast::buffers_to_string(buffer.data()));
  }

 private:
  boost::asio::io_context ioc_;
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_;
};

}  // namespace pingpong::testing
