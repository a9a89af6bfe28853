// The WebSocket `/ws` session (docs/api.md, "WebSocket /ws"): the entry point the HTTP server
// calls when a request asks for an upgrade on /ws.
#pragma once

#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>

namespace pingpong {
struct AppContext;
}

namespace pingpong::ws {

// Takes over `stream` (a connection whose `upgrade` request was read whole by the HTTP server,
// with the path /ws) and runs the WebSocket session on it: accepts the upgrade, then serves
// subscribe/unsubscribe/set_objectives/set_strategy messages and sends the subscribed matches'
// events through ctx.hub. Returns at once: the session lives on, on its own strand of the
// stream's executor, until the connection closes. The caller's timeouts on `stream` are
// replaced by the WebSocket's own. `ctx` (and ctx.hub) must outlive the session.
// The coach token may come as `Authorization: Bearer <token>` on `upgrade`.
void run_session(boost::beast::tcp_stream&& stream,
                 boost::beast::http::request<boost::beast::http::string_body>&& upgrade,
                 const AppContext& ctx);

}  // namespace pingpong::ws
