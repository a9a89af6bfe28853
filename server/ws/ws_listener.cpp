#include "server/ws/ws_listener.hpp"

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/string_body.hpp>

#include "server/app/context.hpp"
#include "server/ws/ws_session.hpp"

namespace pingpong::ws {

namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

struct Upgrade {
  beast::tcp_stream stream;
  beast::flat_buffer buffer;
  bhttp::request<bhttp::string_body> request;
  explicit Upgrade(tcp::socket&& s) : stream(std::move(s)) {}
};

}  // namespace

WsListener::WsListener(net::io_context& ioc, const AppContext& ctx, const tcp::endpoint& endpoint)
    : ioc_(ioc), ctx_(ctx), acceptor_(ioc, endpoint) {}

unsigned short WsListener::port() const { return acceptor_.local_endpoint().port(); }

void WsListener::run() { accept(); }

void WsListener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
  });
}

void WsListener::accept() {
  acceptor_.async_accept(net::make_strand(ioc_), [self = shared_from_this()](
                                                     beast::error_code ec, tcp::socket socket) {
    if (ec) return;  // closed
    auto up = std::make_shared<Upgrade>(std::move(socket));
    up->stream.expires_after(std::chrono::seconds(15));
    bhttp::async_read(up->stream, up->buffer, up->request,
                      [up, &ctx = self->ctx_](beast::error_code rec, std::size_t) {
                        if (rec) return;
                        up->stream.expires_never();
                        run_session(std::move(up->stream), std::move(up->request), ctx);
                      });
    self->accept();
  });
}

}  // namespace pingpong::ws
