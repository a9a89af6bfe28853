// One HTTP connection (after Boost.Beast's advanced server example): its own strand, kept alive
// by shared_from_this() in every pending handler; reads one request at a time with a parser
// whose body and header limits are set before reading; answers through the router; keeps the
// connection open between requests (idle timeout) and hands /ws upgrades to the WebSocket side.
#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/parser.hpp>

#include <chrono>
#include <memory>
#include <optional>

#include "server/app/context.hpp"
#include "server/http/router.hpp"
#include "server/http/types.hpp"

namespace pingpong::http {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  // `socket` must be bound to a strand; `ctx` outlives the session. With a `compute` pool,
  // POST /api/plan and /api/simulate (CPU-bound, up to seconds for a large swarm) are answered
  // on it, so that they never hold up the I/O threads; without one, on the I/O thread.
  HttpSession(boost::asio::ip::tcp::socket&& socket, const AppContext& ctx,
              boost::asio::thread_pool* compute = nullptr);
  void run();

 private:
  void start_read();
  void on_first_bytes(boost::beast::error_code ec, std::size_t bytes);
  void read_request();
  void on_header(boost::beast::error_code ec, std::size_t bytes);
  void on_continue_written(boost::beast::error_code ec, std::size_t bytes);
  void read_rest();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void answer(Request&& req);
  void respond(const Request& req, Response&& res);
  void write(Response&& res, bool linger);
  void on_write(bool close, bool linger, boost::beast::error_code ec, std::size_t bytes);
  void drain();
  void on_drain(boost::beast::error_code ec, std::size_t bytes);
  void close();

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<bhttp::request_parser<bhttp::string_body>> parser_;
  const AppContext& ctx_;
  boost::asio::thread_pool* compute_;
  ClientInfo client_;  // the remote address's rate-limit key
  std::optional<Response> res_;  // the answer being written
  // "100 Continue", being written to a client that sent "Expect: 100-continue" (curl does for
  // bodies over 1 KiB, and would otherwise wait a second before sending the body).
  std::optional<bhttp::response<bhttp::empty_body>> continue_;
  bool first_ = true;
  std::size_t drained_ = 0;
  std::chrono::steady_clock::time_point started_;
};

}  // namespace pingpong::http
