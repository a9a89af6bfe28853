// Accepts connections and starts an HttpSession, on its own strand, for each.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>

#include <memory>

#include "server/app/context.hpp"

namespace pingpong::http {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Opens, binds and listens (throws boost::system::system_error, e.g. the port is taken).
  // `compute`: the pool for plans and simulations (see HttpSession), or nullptr.
  Listener(boost::asio::io_context& ioc, const AppContext& ctx,
           const boost::asio::ip::tcp::endpoint& endpoint,
           boost::asio::thread_pool* compute = nullptr);
  void run();   // starts accepting
  void stop();  // closes the acceptor (from any thread): no new connections
  boost::asio::ip::tcp::endpoint local_endpoint() const { return endpoint_; }

 private:
  void do_accept();
  void on_accept(boost::system::error_code ec, boost::asio::ip::tcp::socket socket);

  boost::asio::io_context& ioc_;
  const AppContext& ctx_;
  boost::asio::thread_pool* compute_;
  boost::asio::strand<boost::asio::io_context::executor_type> strand_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::ip::tcp::endpoint endpoint_;
};

}  // namespace pingpong::http
