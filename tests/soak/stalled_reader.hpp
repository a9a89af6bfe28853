// A WebSocket client that subscribes to every match and then never reads (pingpong_soak
// --stalled-readers): its socket's receive buffer is made small, so that the server's queue for
// it, not the kernel, takes the backlog. The server must drop it (close 1008 once it is 1024
// messages or 8 MiB behind) without its memory growing or the other watchers noticing. At the end
// the soak drains it to learn whether the server dropped it: the data the kernel held, then a
// close frame and the end of the stream.
#pragma once

#include <poll.h>
#include <sys/socket.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <string>

namespace pingpong::soak {

class StalledReader {
 public:
  explicit StalledReader(const boost::asio::ip::tcp::endpoint& endpoint) : ws_(ioc_) {
    auto& socket = ws_.next_layer();
    socket.open(endpoint.protocol());
    socket.set_option(boost::asio::socket_base::receive_buffer_size(4096));
    socket.connect(endpoint);
    ws_.handshake("127.0.0.1", "/ws");
    ws_.text(true);
    const std::string subscribe = R"({"type":"subscribe","match":"all"})";
    ws_.write(boost::asio::buffer(subscribe));
  }

  // Reads and drops whatever arrives for at most `limit`: true when the stream ended (the server
  // closed the connection), false when data still came or the wait ran out. `bytes` counts what
  // was read.
  bool drained_to_end(std::chrono::seconds limit, long long* bytes) {
    const int fd = ws_.next_layer().native_handle();
    const auto deadline = std::chrono::steady_clock::now() + limit;
    char chunk[65536];
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd, POLLIN, 0};
      if (poll(&p, 1, 1000) <= 0) continue;
      const ssize_t n = recv(fd, chunk, sizeof chunk, 0);
      if (n == 0) return true;
      if (n < 0) return errno == ECONNRESET;
      *bytes += n;
    }
    return false;
  }

 private:
  boost::asio::io_context ioc_;  // never run: the handshake and the subscribe are synchronous
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_;
};

}  // namespace pingpong::soak
