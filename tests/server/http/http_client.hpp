// A blocking Beast HTTP client for the tests: one request per connection, or several on one
// kept-alive connection, and raw bytes for requests a well-behaved client cannot send.
#pragma once

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace pingpong::testing {

namespace bhttp = boost::beast::http;
using HttpResponse = bhttp::response<bhttp::string_body>;
using Headers = std::vector<std::pair<std::string, std::string>>;

class HttpClient {
 public:
  explicit HttpClient(unsigned short port) : stream_(ioc_) {
    stream_.expires_after(std::chrono::seconds(60));
    stream_.connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"),
                                                   port));
  }
  ~HttpClient() {
    boost::beast::error_code ignored;
    stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ignored);
  }

  HttpResponse send(bhttp::verb method, const std::string& target, const std::string& body = {},
                    const Headers& headers = {}) {
    bhttp::request<bhttp::string_body> req{method, target, 11};
    req.set(bhttp::field::host, "127.0.0.1");
    req.keep_alive(true);
    bool has_type = false;
    for (const auto& [name, value] : headers) {
      req.set(name, value);
      has_type = has_type || name == "Content-Type";
    }
    if (!body.empty() && !has_type) req.set(bhttp::field::content_type, "application/json");
    req.body() = body;
    if (!body.empty() || method == bhttp::verb::post || method == bhttp::verb::put) {
      req.prepare_payload();
    }
    stream_.expires_after(std::chrono::seconds(60));
    bhttp::write(stream_, req);
    return receive(method == bhttp::verb::head);
  }

  // Writes bytes as they are (no framing of ours).
  void send_raw(const std::string& bytes) {
    stream_.expires_after(std::chrono::seconds(60));
    boost::asio::write(stream_, boost::asio::buffer(bytes));
  }

  // `head`: the answer to a HEAD request (headers only, whatever its Content-Length says).
  HttpResponse receive(bool head = false) {
    bhttp::response_parser<bhttp::string_body> parser;
    parser.body_limit(64u << 20);
    parser.skip(head);
    stream_.expires_after(std::chrono::seconds(60));
    bhttp::read(stream_, buffer_, parser);
    return parser.release();
  }

  // Whether the server closed the connection: a read ends with end of file (or a reset) within
  // `wait`, not by this client's timeout.
  bool closed_by_server(std::chrono::milliseconds wait) {
    stream_.expires_after(wait);
    char byte = 0;
    boost::beast::error_code ec;
    stream_.read_some(boost::asio::buffer(&byte, 1), ec);
    return ec == boost::asio::error::eof || ec == boost::asio::error::connection_reset;
  }

 private:
  boost::asio::io_context ioc_;
  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
};

inline HttpResponse http_request(unsigned short port, bhttp::verb method, const std::string& target,
                                 const std::string& body = {}, const Headers& headers = {}) {
  HttpClient client(port);
  return client.send(method, target, body, headers);
}

}  // namespace pingpong::testing
