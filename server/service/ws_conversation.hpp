// What one WebSocket client says and may do (issue 18: the session only moves bytes): whether
// it is the coach, its subscriptions in the hub, and its coach commands to the match service
// (docs/api.md, "WebSocket /ws"). The session (server/ws/ws_session.cpp) hands it each text
// frame and sends what it answers, in order; the events of the matches it subscribed to reach
// the session through the hub, as the hub::Subscriber the session is. One per connection, used
// on the connection's strand only.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "server/api/json_util.hpp"

namespace pingpong {
struct AppContext;
}
namespace pingpong::hub {
class Subscriber;
}

namespace pingpong::service {

// The upgrade request's `Authorization` value carries the coach token (auth::check_bearer).
bool coach_by_authorization(std::string_view authorization, const std::string& token);

class WsConversation {
 public:
  // `coach`: the upgrade request carried the token. `ctx` must outlive it.
  WsConversation(const AppContext& ctx, bool coach) : ctx_(ctx), coach_(coach) {}

  // One text frame of the client → the frames to send back, in order: subscribed (and, for a
  // match that is not running, its stored match_over), unsubscribed, ack, or one error frame
  // (400 naming the member, 401 a coach command without the token, 403 a wrong token, 404 an
  // unknown match, 409 a match not running, 500). `self` is subscribed to the hub.
  std::vector<api::json> handle(std::string_view text,
                                const std::shared_ptr<hub::Subscriber>& self);

  // A binary frame's answer: 400, "messages must be JSON text frames".
  static api::json binary_frame_refused();

  bool coach() const { return coach_; }

 private:
  const AppContext& ctx_;
  bool coach_;
};

}  // namespace pingpong::service
