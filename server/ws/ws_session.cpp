#include "server/ws/ws_session.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <memory>
#include <string>
#include <utility>

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/field.hpp>
#include <boost/beast/version.hpp>
#include <boost/beast/websocket.hpp>
#include <spdlog/spdlog.h>

#include "server/api/json_util.hpp"
#include "server/app/context.hpp"
#include "server/hub/hub.hpp"
#include "server/service/ws_conversation.hpp"

namespace pingpong::ws {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using api::json;

namespace {

// The upgrade request's Authorization value, or "" (no header).
std::string_view authorization(const http::request<http::string_body>& request) {
  const auto it = request.find(http::field::authorization);
  if (it == request.end()) return {};
  return {it->value().data(), it->value().size()};
}

constexpr int kSendBufferBytes = 128 * 1024;  // Linux doubles it

class Session : public hub::Subscriber, public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket&& socket, http::request<http::string_body>&& upgrade, const AppContext& ctx)
      : ws_(std::move(socket)), upgrade_(std::move(upgrade)), ctx_(ctx),
        conversation_(ctx, service::coach_by_authorization(authorization(upgrade_),
                                                           ctx.coach_token)),
        close_timer_(ws_.get_executor()) {
    if (ctx_.hub) ctx_.hub->session_opened();
  }
  ~Session() override {
    if (ctx_.hub) {
      ctx_.hub->remove(this);
      ctx_.hub->session_closed();
    }
  }

  void start() {
    // A fixed kernel send buffer (no autotuning to megabytes): a client that stops reading is
    // then seen behind by the session's own bounded queue within ~256 KiB, not after MiBs.
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(
        net::socket_base::send_buffer_size(kSendBufferBytes), ignored);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::server, "pingpong");
    }));
    ws_.read_message_max(ctx_.limits.ws_message_bytes);
    ws_.text(true);
    ws_.async_accept(upgrade_, [self = shared_from_this()](beast::error_code ec) {
      self->on_accept(ec);
    });
  }

  // Any thread (a match's publisher): count it against the bound, then hand it to the strand.
  void deliver(std::int64_t /*match_id*/, const hub::Message& message) override {
    if (dropped_.load()) return;
    const std::size_t n = queued_messages_.fetch_add(1) + 1;
    const std::size_t b = queued_bytes_.fetch_add(message->size()) + message->size();
    if (n > ctx_.limits.ws_queue_messages || b > ctx_.limits.ws_queue_bytes) {
      queued_messages_.fetch_sub(1);
      queued_bytes_.fetch_sub(message->size());
      if (!dropped_.exchange(true)) {
        net::post(ws_.get_executor(), [self = shared_from_this()] { self->drop(); });
      }
      return;
    }
    net::post(ws_.get_executor(), [self = shared_from_this(), message] {
      self->enqueue(message, true);
    });
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return;  // not a WebSocket handshake after all, or the peer left
    accepted_ = true;
    do_read();
  }

  void do_read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      // Closed by the peer, too big (Beast closes with 1009), or dropped: the session ends when
      // the last handler lets go of it.
      if (ctx_.hub) ctx_.hub->remove(this);
      close_timer_.cancel();
      return;
    }
    const bool binary = ws_.got_binary();
    std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (binary) {
      reply(service::WsConversation::binary_frame_refused());
    } else {
      for (const json& answer : conversation_.handle(text, shared_from_this())) reply(answer);
    }
    if (!dropped_.load()) do_read();
  }

  // A reply to this client (on the strand); counts against the bound like the events.
  void reply(const json& message) {
    auto text = std::make_shared<const std::string>(api::dump_json(message));
    queued_messages_.fetch_add(1);
    queued_bytes_.fetch_add(text->size());
    enqueue(text, true);
  }

  // On the strand. `counted`: the message was added to the counters.
  void enqueue(const hub::Message& message, bool /*counted*/) {
    if (dropped_.load() || closing_) {
      release(*message);
      return;
    }
    queue_.push_back(message);
    if (queue_.size() == 1 && accepted_) do_write();
  }

  void release(const std::string& message) {
    queued_messages_.fetch_sub(1);
    queued_bytes_.fetch_sub(message.size());
  }

  void do_write() {
    writing_ = true;
    ws_.async_write(net::buffer(*queue_.front()),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->on_write(ec);
                    });
  }

  void on_write(beast::error_code ec) {
    writing_ = false;
    release(*queue_.front());
    queue_.pop_front();
    if (ec) {
      if (ctx_.hub) ctx_.hub->remove(this);
      dropped_.store(true);
      while (!queue_.empty()) {
        release(*queue_.front());
        queue_.pop_front();
      }
      return;
    }
    if (dropped_.load()) {
      start_close();
      return;
    }
    if (!queue_.empty()) do_write();
  }

  // Too slow: unsubscribe, forget the queue, close with 1008; if the close cannot be written
  // within a second (the client reads nothing), cut the connection.
  void drop() {
    if (closing_) return;
    if (ctx_.hub) ctx_.hub->remove(this);
    // Keep the message being written (its buffer is in use); drop the rest.
    while (queue_.size() > (writing_ ? 1u : 0u)) {
      release(*queue_.back());
      queue_.pop_back();
    }
    close_timer_.expires_after(std::chrono::seconds(1));
    close_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec) return;  // cancelled: closed in time
      beast::error_code ignored;
      beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
      beast::get_lowest_layer(self->ws_).socket().close(ignored);
    });
    if (!writing_) start_close();
  }

  void start_close() {
    if (closing_) return;
    closing_ = true;
    if (!accepted_) return;
    ws_.async_close(websocket::close_reason(websocket::close_code::policy_error, "too slow"),
                    [self = shared_from_this()](beast::error_code) {
                      self->close_timer_.cancel();
                    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  http::request<http::string_body> upgrade_;
  const AppContext& ctx_;
  service::WsConversation conversation_;  // who the client is and what it asked (on the strand)
  net::steady_timer close_timer_;
  beast::flat_buffer buffer_;
  std::deque<hub::Message> queue_;
  std::atomic<std::size_t> queued_messages_{0};
  std::atomic<std::size_t> queued_bytes_{0};
  std::atomic<bool> dropped_{false};
  bool accepted_ = false;
  bool writing_ = false;
  bool closing_ = false;
};

}  // namespace

void run_session(beast::tcp_stream&& stream, http::request<http::string_body>&& upgrade,
                 const AppContext& ctx) {
  // The session gets a strand of its own: its socket is re-created on a strand of the stream's
  // executor, so every handler (reads, writes, timers, the posted deliveries) is serialised.
  tcp::socket old = stream.release_socket();
  beast::error_code ec;
  const auto endpoint = old.local_endpoint(ec);
  if (ec) return;  // the peer already left
  net::any_io_executor strand = net::make_strand(old.get_executor());
  const auto native = old.release(ec);
  if (ec) return;
  try {
    tcp::socket socket(strand, endpoint.protocol(), native);
    std::make_shared<Session>(std::move(socket), std::move(upgrade), ctx)->start();
  } catch (const std::exception& e) {
    ::close(native);
    spdlog::error("ws: cannot start a session: {}", e.what());
  }
}

}  // namespace pingpong::ws
