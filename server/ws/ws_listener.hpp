// A minimal listener that serves only the WebSocket: it reads each connection's first HTTP
// request and hands it to ws::run_session. For the WebSocket tests and ws_bench, which exercise
// this half alone; the server itself accepts through http::Listener (server/http/), which routes
// /ws upgrades to the same run_session.
#pragma once

#include <memory>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

namespace pingpong {
struct AppContext;
}

namespace pingpong::ws {

class WsListener : public std::enable_shared_from_this<WsListener> {
 public:
  // Binds and listens on `endpoint` (port 0: any free port). Throws boost::system::system_error.
  WsListener(boost::asio::io_context& ioc, const AppContext& ctx,
             const boost::asio::ip::tcp::endpoint& endpoint);
  unsigned short port() const;
  void run();   // starts accepting
  void stop();  // closes the acceptor (any thread)

 private:
  void accept();
  boost::asio::io_context& ioc_;
  const AppContext& ctx_;
  boost::asio::ip::tcp::acceptor acceptor_;
};

}  // namespace pingpong::ws
