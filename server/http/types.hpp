// The request and response types of the HTTP server: whole messages with string bodies (the
// request body limit is 1 MiB and the dashboard's files are small, so nothing streams).
#pragma once

#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>

namespace pingpong::http {

namespace bhttp = boost::beast::http;
using Request = bhttp::request<bhttp::string_body>;
using Response = bhttp::response<bhttp::string_body>;

}  // namespace pingpong::http
