#include "server/http/http_session.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/core/string.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "server/http/compute_queue.hpp"
#include "server/http/problem.hpp"
#include "server/http/rate_limit.hpp"
#include "server/http/router.hpp"
#include "server/ws/ws_session.hpp"

namespace pingpong::http {

namespace beast = boost::beast;
namespace net = boost::asio;

namespace {

// After an answer to a request that was not read whole (413, 431), the rest of what the client
// sends is read and dropped for this long (or this many bytes), so that it can read the answer
// instead of getting a reset from a close with unread data.
constexpr std::chrono::seconds kLingerTime{5};
constexpr std::size_t kLingerBytes = 64u << 20;
constexpr std::chrono::seconds kWriteTimeout{30};

bool is_http_error(const beast::error_code& ec) {
  return ec.category() == beast::error_code(bhttp::error::end_of_stream).category();
}

std::string_view view(beast::string_view s) { return {s.data(), s.size()}; }

}  // namespace

HttpSession::HttpSession(net::ip::tcp::socket&& socket, const AppContext& ctx,
                         net::thread_pool* compute)
    : stream_(std::move(socket)), ctx_(ctx), compute_(compute) {
  beast::error_code ec;
  const auto remote = stream_.socket().remote_endpoint(ec);
  if (!ec) client_.key = client_key(remote.address());
}

void HttpSession::run() {
  // On the connection's strand from the start.
  net::dispatch(stream_.get_executor(),
                beast::bind_front_handler(&HttpSession::start_read, shared_from_this()));
}

void HttpSession::start_read() {
  parser_.emplace();
  parser_->body_limit(ctx_.limits.body_bytes);
  parser_->header_limit(static_cast<std::uint32_t>(ctx_.limits.header_bytes));
  if (first_ || buffer_.size() > 0) {
    read_request();
    return;
  }
  // A kept-alive connection: the next request may start within the idle timeout; once it has
  // started it must arrive whole within the read timeout.
  stream_.expires_after(ctx_.limits.idle_timeout);
  stream_.async_read_some(buffer_.prepare(4096),
                          beast::bind_front_handler(&HttpSession::on_first_bytes,
                                                    shared_from_this()));
}

void HttpSession::on_first_bytes(beast::error_code ec, std::size_t bytes) {
  if (ec) {
    if (ec != net::error::eof && ec != beast::error::timeout) {
      spdlog::debug("connection: {}", ec.message());
    }
    close();
    return;
  }
  buffer_.commit(bytes);
  read_request();
}

void HttpSession::read_request() {
  first_ = false;
  stream_.expires_after(ctx_.limits.read_timeout);
  bhttp::async_read_header(stream_, buffer_, *parser_,
                           beast::bind_front_handler(&HttpSession::on_header, shared_from_this()));
}

// The header is in (a Content-Length over the body limit is already an error here, so a client
// that waits for "100 Continue" gets its 413 without sending the body).
void HttpSession::on_header(beast::error_code ec, std::size_t bytes) {
  if (ec || parser_->is_done()) {
    on_read(ec, bytes);
    return;
  }
  const auto expect = parser_->get()[bhttp::field::expect];
  if (beast::iequals(expect, "100-continue") && parser_->get().version() >= 11) {
    continue_.emplace(bhttp::status::continue_, parser_->get().version());
    bhttp::async_write(stream_, *continue_,
                       beast::bind_front_handler(&HttpSession::on_continue_written,
                                                 shared_from_this()));
    return;
  }
  read_rest();
}

void HttpSession::on_continue_written(beast::error_code ec, std::size_t /*bytes*/) {
  continue_.reset();
  if (ec) {
    spdlog::debug("write: {}", ec.message());
    close();
    return;
  }
  read_rest();
}

void HttpSession::read_rest() {
  bhttp::async_read(stream_, buffer_, *parser_,
                    beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
}

void HttpSession::on_read(beast::error_code ec, std::size_t /*bytes*/) {
  started_ = std::chrono::steady_clock::now();
  if (ec == bhttp::error::end_of_stream || ec == net::error::eof) {
    close();
    return;
  }
  if (ec == bhttp::error::body_limit) {
    spdlog::warn("413: request body over {} bytes", ctx_.limits.body_bytes);
    write(problem(413,
                  "the request body is larger than " + std::to_string(ctx_.limits.body_bytes) +
                      " bytes",
                  {}, 11, false),
          true);
    return;
  }
  if (ec == bhttp::error::header_limit) {
    spdlog::warn("431: request headers over {} bytes", ctx_.limits.header_bytes);
    write(problem(431,
                  "the request's headers are larger than " +
                      std::to_string(ctx_.limits.header_bytes) + " bytes",
                  {}, 11, false),
          true);
    return;
  }
  if (ec == beast::error::timeout) {
    spdlog::debug("connection: request not read within {} s", ctx_.limits.read_timeout.count());
    close();
    return;
  }
  if (ec) {
    if (is_http_error(ec)) {
      spdlog::warn("400: malformed HTTP request: {}", ec.message());
      write(problem(400, "malformed HTTP request: " + ec.message(), {}, 11, false), true);
    } else {
      spdlog::debug("connection: {}", ec.message());
      close();
    }
    return;
  }
  Request req = parser_->release();
  const auto target = view(req.target());
  if (beast::websocket::is_upgrade(req) && (target == "/ws" || target.starts_with("/ws?"))) {
    spdlog::debug("GET {} → WebSocket", target);
    stream_.expires_never();
    ws::run_session(std::move(stream_), std::move(req), ctx_);
    return;
  }
  answer(std::move(req));
}

void HttpSession::answer(Request&& req) {
  const auto target = view(req.target());
  const bool heavy = req.method() == bhttp::verb::post &&
                     (target == "/api/plan" || target == "/api/simulate");
  if (compute_ != nullptr && heavy) {
    // The rate limit here, so that a refused request does not wait behind the pool's queue.
    if (auto refused = admit(req, ctx_, client_)) {
      respond(req, std::move(*refused));
      return;
    }
    ComputeQueue* queue = ctx_.compute_queue;
    if (queue != nullptr && !queue->try_enter()) {
      respond(req, unavailable(req, ctx_,
                               "the plan pool is full (" + std::to_string(queue->capacity()) +
                                   " requests queued or running): try again shortly",
                               kRetryAfterPoolFull));
      return;
    }
    // On the pool, then back on the connection's strand to write.
    net::post(*compute_, [self = shared_from_this(), req = std::move(req), queue]() mutable {
      ClientInfo admitted = self->client_;
      admitted.admitted = true;
      Response res = handle(req, self->ctx_, admitted);
      if (queue != nullptr) queue->leave();
      net::post(self->stream_.get_executor(),
                [self, req = std::move(req), res = std::move(res)]() mutable {
                  self->respond(req, std::move(res));
                });
    });
    return;
  }
  respond(req, handle(req, ctx_, client_));
}

void HttpSession::respond(const Request& req, Response&& res) {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(
                      std::chrono::steady_clock::now() - started_)
                      .count();
  const int status = static_cast<int>(res.result_int());
  if (status >= 500) {
    spdlog::error("{} {} {} {} us", view(req.method_string()), view(req.target()), status, us);
  } else {
    spdlog::debug("{} {} {} {} us", view(req.method_string()), view(req.target()), status, us);
  }
  write(std::move(res), false);
}

void HttpSession::write(Response&& res, bool linger) {
  res_.emplace(std::move(res));
  const bool close_after = linger || res_->need_eof();
  stream_.expires_after(kWriteTimeout);
  bhttp::async_write(stream_, *res_,
                     beast::bind_front_handler(&HttpSession::on_write, shared_from_this(),
                                               close_after, linger));
}

void HttpSession::on_write(bool close_after, bool linger, beast::error_code ec,
                           std::size_t /*bytes*/) {
  res_.reset();
  if (ec) {
    spdlog::debug("write: {}", ec.message());
    close();
    return;
  }
  if (linger) {
    beast::error_code ignored;
    stream_.socket().shutdown(net::ip::tcp::socket::shutdown_send, ignored);
    drained_ = 0;
    stream_.expires_after(kLingerTime);
    drain();
    return;
  }
  if (close_after) {
    close();
    return;
  }
  start_read();
}

void HttpSession::drain() {
  buffer_.clear();
  stream_.async_read_some(buffer_.prepare(64 * 1024),
                          beast::bind_front_handler(&HttpSession::on_drain, shared_from_this()));
}

void HttpSession::on_drain(beast::error_code ec, std::size_t bytes) {
  drained_ += bytes;
  if (ec || drained_ > kLingerBytes) {
    beast::error_code ignored;
    stream_.socket().close(ignored);
    return;
  }
  drain();
}

void HttpSession::close() {
  beast::error_code ignored;
  stream_.socket().shutdown(net::ip::tcp::socket::shutdown_send, ignored);
  stream_.socket().close(ignored);
}

}  // namespace pingpong::http
