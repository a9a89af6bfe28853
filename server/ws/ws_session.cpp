#include "server/ws/ws_session.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <iostream>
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

#include "server/api/errors.hpp"
#include "server/api/json_util.hpp"
#include "server/app/context.hpp"
#include "server/auth/bearer.hpp"
#include "server/service/match_service.hpp"
#include "server/api/history_api.hpp"
#include "server/store/store.hpp"
#include "server/hub/hub.hpp"
#include "server/ws/ws_protocol.hpp"

namespace pingpong::ws {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using api::json;

namespace {

// The upgrade request's Authorization carries the coach token (auth::check_bearer).
bool coach_by_header(const http::request<http::string_body>& request, const std::string& token) {
  const auto it = request.find(http::field::authorization);
  if (it == request.end()) return false;
  const std::string_view value(it->value().data(), it->value().size());
  return auth::check_bearer(value, token) == auth::Bearer::kRight;
}

json error_message(int status, const std::string& title, const std::string& detail,
                   const std::string& field) {
  return json{{"type", "error"},
              {"payload",
               {{"status", status},
                {"title", title},
                {"detail", detail},
                {"field", field.empty() ? json(nullptr) : json(field)}}}};
}

constexpr int kSendBufferBytes = 128 * 1024;  // Linux doubles it

class Session : public hub::Subscriber, public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket&& socket, http::request<http::string_body>&& upgrade, const AppContext& ctx)
      : ws_(std::move(socket)), upgrade_(std::move(upgrade)), ctx_(ctx),
        close_timer_(ws_.get_executor()) {
    if (ctx_.hub) ctx_.hub->session_opened();
    coach_ = coach_by_header(upgrade_, ctx_.coach_token);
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
      reply(error_message(400, "Bad Request", "messages must be JSON text frames", ""));
    } else {
      handle(text);
    }
    if (!dropped_.load()) do_read();
  }

  void handle(const std::string& text) {
    try {
      ClientFrame frame = read_client_frame(text);
      // A coach command without the token is refused before its members are looked at.
      if (is_coach_command(frame.type) && !coach_) {
        throw api::ApiError(401, "Unauthorized",
                            std::string(type_name(frame.type)) +
                                " needs the coach token (in subscribe or the upgrade request)");
      }
      const ClientMessage message = decode_client_frame(std::move(frame));
      switch (message.type) {
        case MessageType::kSubscribe:
          subscribe(message);
          break;
        case MessageType::kUnsubscribe:
          unsubscribe(message.match);
          break;
        case MessageType::kSetObjectives:
        case MessageType::kSetStrategy:
          coach_command(message);
          break;
      }
    } catch (const api::FieldError& e) {
      reply(error_message(400, "Bad Request", e.reason(), e.field()));
    } catch (const api::ApiError& e) {
      reply(error_message(e.status(), e.title(), e.what(), e.field()));
    } catch (const std::exception& e) {
      spdlog::error("ws: internal error: {}", e.what());
      reply(error_message(500, "Internal Server Error", "internal error", ""));
    }
  }

  void subscribe(const ClientMessage& message) {
    const MatchRef& ref = message.match;
    if (message.token) {
      if (!auth::same_token(*message.token, ctx_.coach_token)) {
        throw api::ApiError(403, "Forbidden", "wrong coach token", "token");
      }
      coach_ = true;
    }
    if (!ref.all && ctx_.store) {  // ApiError 404 if none
      api::store_call([&] { return ctx_.store->match_status(ref.id); });
    }
    // Exactly one match_over per subscription, even while the match ends: asked before the
    // subscription, "running" means the hub will hand out its match_over unless it already has
    // (the hub says so, under the lock it hands it out with); a match not running here (an
    // earlier run's, or over) gets the stored Match. A match of this server that is over has
    // handed out its last message before it stops counting as running.
    const bool was_running = ctx_.matches && ctx_.matches->is_running(ref.id);
    bool ended = false;
    if (ctx_.hub) {
      if (ref.all) {
        ctx_.hub->subscribe_all(shared_from_this());
      } else {
        ended = ctx_.hub->subscribe(ref.id, shared_from_this());
      }
    }
    reply(json{{"type", "subscribed"},
               {"payload", {{"match", encode_match_ref(ref)}, {"coach", coach_}}}});
    if (!ref.all && ctx_.store && (ended || !was_running)) {
      json match = api::match_json(*ctx_.store, ref.id);
      match.erase("games_detail");
      reply(json{{"type", "match_over"}, {"match", ref.id}, {"payload", std::move(match)}});
    }
  }

  void unsubscribe(const MatchRef& ref) {
    if (ctx_.hub) {
      if (ref.all) {
        ctx_.hub->unsubscribe_all(this);
      } else {
        ctx_.hub->unsubscribe(ref.id, this);
      }
    }
    reply(json{{"type", "unsubscribed"}, {"payload", {{"match", encode_match_ref(ref)}}}});
  }

  void coach_command(const ClientMessage& message) {
    if (!ctx_.matches) throw api::ApiError(503, "Service Unavailable", "no match service");
    const std::int64_t id = message.match.id;
    const int from = message.type == MessageType::kSetObjectives
                         ? ctx_.matches->set_objectives(id, message.payload)
                         : ctx_.matches->set_strategy(id, message.payload);
    reply(json{{"type", "ack"},
               {"payload",
                {{"request", std::string(type_name(message.type))}, {"match", id},
                 {"from_rally", from}}}});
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
  net::steady_timer close_timer_;
  beast::flat_buffer buffer_;
  std::deque<hub::Message> queue_;
  std::atomic<std::size_t> queued_messages_{0};
  std::atomic<std::size_t> queued_bytes_{0};
  std::atomic<bool> dropped_{false};
  bool accepted_ = false;
  bool writing_ = false;
  bool closing_ = false;
  bool coach_ = false;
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
