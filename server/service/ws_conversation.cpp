#include "server/service/ws_conversation.hpp"

#include <spdlog/spdlog.h>

#include "server/api/errors.hpp"
#include "server/api/history_api.hpp"
#include "server/api/ws_messages.hpp"
#include "server/app/context.hpp"
#include "server/auth/bearer.hpp"
#include "server/hub/hub.hpp"
#include "server/service/match_service.hpp"
#include "server/service/peer_feed.hpp"
#include "server/store/store.hpp"

namespace pingpong::service {

using api::ClientMessage;
using api::ClientMessageType;
using api::json;
using api::MatchRef;

bool coach_by_authorization(std::string_view authorization, const std::string& token) {
  return auth::check_bearer(authorization, token) == auth::Bearer::kRight;
}

json WsConversation::binary_frame_refused() {
  return api::encode_error_frame(400, "Bad Request", "messages must be JSON text frames", "");
}

namespace {

void subscribe(const AppContext& ctx, bool& coach, const ClientMessage& message,
               const std::shared_ptr<hub::Subscriber>& self, std::vector<json>& out) {
  const MatchRef& ref = message.match;
  if (message.token) {
    if (!auth::same_token(*message.token, ctx.coach_token)) {
      throw api::ApiError(403, "Forbidden", "wrong coach token", "token");
    }
    coach = true;
  }
  std::string status;
  if (!ref.all && ctx.store) {  // ApiError 404 if none
    status = api::store_call([&] { return ctx.store->match_status(ref.id); });
  }
  // Exactly one match_over per subscription, even while the match ends: asked before the
  // subscription, "running" means the hub will hand out its match_over unless it already has
  // (the hub says so, under the lock it hands it out with); a match not running here (an
  // earlier run's, or over) gets the stored Match. A match of this server that is over has
  // handed out its last message before it stops counting as running.
  // On a shared database a match running on another server counts as running: its envelopes,
  // match_over included, reach the hub through the PeerFeed (peer_feed.hpp).
  const bool was_running = (ctx.matches && ctx.matches->is_running(ref.id)) ||
                           (ctx.store && ctx.store->shared() && status == "running");
  bool ended = false;
  // A match that is not running is not subscribed: its one match_over is the stored one below
  // (without a store there is no telling: subscribed).
  if (ctx.hub) {
    if (ref.all) {
      ctx.hub->subscribe_all(self);
    } else if (was_running || !ctx.store) {
      ended = ctx.hub->subscribe(ref.id, self);
    }
  }
  // Another server's match: the feed follows it from its stored stream on, whatever it heard.
  if (!ref.all && !ended && was_running && ctx.peers &&
      !(ctx.matches && ctx.matches->is_running(ref.id))) {
    ctx.peers->follow(ref.id);
  }
  out.push_back(json{{"type", "subscribed"},
                     {"payload", {{"match", api::encode_match_ref(ref)}, {"coach", coach}}}});
  if (!ref.all && ctx.store && (ended || !was_running)) {
    json match = api::match_json(*ctx.store, ref.id);
    match.erase("games_detail");
    out.push_back(json{{"type", "match_over"}, {"match", ref.id}, {"payload", std::move(match)}});
  }
}

json unsubscribe(const AppContext& ctx, const MatchRef& ref, hub::Subscriber* self) {
  if (ctx.hub) {
    if (ref.all) {
      ctx.hub->unsubscribe_all(self);
    } else {
      ctx.hub->unsubscribe(ref.id, self);
    }
  }
  return json{{"type", "unsubscribed"}, {"payload", {{"match", api::encode_match_ref(ref)}}}};
}

json coach_command(const AppContext& ctx, const ClientMessage& message) {
  if (!ctx.matches) throw api::ApiError(503, "Service Unavailable", "no match service");
  const std::int64_t id = message.match.id;
  const bool objectives = message.type == ClientMessageType::kSetObjectives;
  // A match running on another server of the shared database: checked here, applied there.
  if (!ctx.matches->is_running(id) && ctx.store && ctx.store->shared() &&
      api::store_call([&] { return ctx.store->match_status(id); }) == "running") {
    if (objectives) {
      ctx.matches->check_objectives(message.payload);
    } else {
      ctx.matches->check_strategy(message.payload);
    }
    try {
      forward_command(*ctx.store, id, std::string(api::type_name(message.type)), message.payload);
    } catch (const std::invalid_argument& e) {
      throw api::ApiError(413, "Content Too Large", e.what(), "payload");
    }
    return json{{"type", "ack"},
                {"payload",
                 {{"request", std::string(api::type_name(message.type))},
                  {"match", id},
                  {"from_rally", nullptr},
                  {"forwarded", true}}}};
  }
  const int from = objectives ? ctx.matches->set_objectives(id, message.payload)
                              : ctx.matches->set_strategy(id, message.payload);
  return json{{"type", "ack"},
              {"payload",
               {{"request", std::string(api::type_name(message.type))},
                {"match", id},
                {"from_rally", from}}}};
}

}  // namespace

std::vector<json> WsConversation::handle(std::string_view text,
                                         const std::shared_ptr<hub::Subscriber>& self) {
  std::vector<json> out;
  try {
    api::ClientFrame frame = api::read_client_frame(text);
    // A coach command without the token is refused before its members are looked at.
    if (api::is_coach_command(frame.type) && !coach_) {
      throw api::ApiError(401, "Unauthorized",
                          std::string(api::type_name(frame.type)) +
                              " needs the coach token (in subscribe or the upgrade request)");
    }
    const ClientMessage message = api::decode_client_frame(std::move(frame));
    switch (message.type) {
      case ClientMessageType::kSubscribe:
        subscribe(ctx_, coach_, message, self, out);
        break;
      case ClientMessageType::kUnsubscribe:
        out.push_back(unsubscribe(ctx_, message.match, self.get()));
        break;
      case ClientMessageType::kSetObjectives:
      case ClientMessageType::kSetStrategy:
        out.push_back(coach_command(ctx_, message));
        break;
    }
  } catch (const api::FieldError& e) {
    out.push_back(api::encode_error_frame(400, "Bad Request", e.reason(), e.field()));
  } catch (const api::ApiError& e) {
    out.push_back(api::encode_error_frame(e.status(), e.title(), e.what(), e.field()));
  } catch (const std::exception& e) {
    spdlog::error("ws: internal error: {}", e.what());
    out.push_back(api::encode_error_frame(500, "Internal Server Error", "internal error", ""));
  }
  return out;
}

}  // namespace pingpong::service
