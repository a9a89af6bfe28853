// The route table and the REST handlers: decode, call the store / services / api layer, answer.
#include <charconv>
#include <chrono>
#include <cstdint>
#include <optional>

#include "server/api/budget.hpp"
#include "server/api/errors.hpp"
#include "server/api/export_csv.hpp"
#include "server/api/history_api.hpp"
#include "server/api/history_query.hpp"
#include "server/api/plan_api.hpp"
#include "server/api/replay_api.hpp"
#include "server/api/robot_api.hpp"
#include "server/api/simulate_api.hpp"
#include "server/http/negotiate.hpp"
#include "server/http/preconditions.hpp"
#include "server/http/router.hpp"
#include "server/service/etag.hpp"
#include "server/service/match_service.hpp"
#include "server/service/settings.hpp"
#include "server/service/training_service.hpp"
#include "server/store/store.hpp"

namespace pingpong::http {

namespace {

using api::json;

template <typename T>
T& need(T* part, const char* what) {
  if (part == nullptr) {
    throw api::ApiError(503, "Service Unavailable", std::string("the server runs without ") + what);
  }
  return *part;
}

// A path's {id}: a positive integer, else there is no such resource.
std::int64_t path_id(const Call& call, const char* what) {
  const std::string& text = call.path.at("id");
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc() || end != text.data() + text.size() || id <= 0) {
    throw api::not_found(std::string("no ") + what + " " + text + " (ids are positive integers)");
  }
  return id;
}

Reply health(const Call& call) {
  call.allow_query({});
  const AppContext& ctx = call.ctx;
  const double uptime =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx.started).count();
  json out;
  out["status"] = "ok";
  out["version"] = ctx.version;
  out["uptime"] = uptime;
  const bool db_ok = ctx.store != nullptr && ctx.store->healthy();
  out["database"] = db_ok ? "ok" : (ctx.store == nullptr ? "none" : "error");
  int running = 0;
  if (ctx.matches != nullptr) {
    running = ctx.matches->running();
  } else if (db_ok) {
    running = ctx.store->count_matches("running");
  }
  out["matches_running"] = running;
  if (!db_ok) out["status"] = "degraded";
  return {200, std::move(out), {}};
}

Reply openapi(const Call& call) {
  call.allow_query({});
  return {200, openapi_document(), {}};
}

Reply asyncapi(const Call& call) {
  call.allow_query({});
  return {200, asyncapi_document(), {}};
}

Reply plan(const Call& call) {
  call.allow_query({});
  const api::PlanJob job = api::decode_plan(call.body());
  if (!call.coach) api::check_plan_budget(job, call.ctx.anonymous.max_evaluations);
  return {200, api::run_plan(job), {}};
}

Reply simulate(const Call& call) {
  call.allow_query({});
  const api::SimulateRequest request = api::decode_simulate(call.body());
  if (!call.coach) api::check_simulate_budget(request, call.ctx.anonymous.max_sim_seconds);
  return {200, api::run_simulate(request), {}};
}

Reply list_robots(const Call& call) {
  call.allow_query({});
  return {200, api::encode_robot_list(), {}};
}

Reply list_strategies(const Call& call) {
  call.allow_query({});
  return {200, need(call.ctx.settings, "settings").strategies(), {}};
}

// The settings' answers carry their ETag; a PUT's If-Match is checked under the settings' lock
// (preconditions.hpp, issue 18).
Reply tagged(json body) {
  Reply reply;
  reply.etag = service::etag_of(body);
  reply.body = std::move(body);
  return reply;
}

service::Precondition if_match_of(const Call& call) {
  return [&req = call.req](const std::string& current) { if_match(req, current); };
}

Reply get_strategy(const Call& call) {
  call.allow_query({});
  return tagged(need(call.ctx.settings, "settings").strategy(call.path.at("name")));
}

Reply put_strategy_config(const Call& call) {
  call.allow_query({});
  auto& settings = need(call.ctx.settings, "settings");
  const std::string& name = call.path.at("name");
  settings.strategy(name);  // 404 before looking at the body
  return tagged(settings.put_strategy_config(name, call.body(), if_match_of(call)));
}

Reply get_objectives(const Call& call) {
  call.allow_query({});
  return tagged(need(call.ctx.settings, "settings").objectives());
}

Reply put_objectives(const Call& call) {
  call.allow_query({});
  auto& settings = need(call.ctx.settings, "settings");
  return tagged(settings.put_objectives(call.body(), if_match_of(call)));
}

Reply start_match(const Call& call) {
  call.allow_query({});
  json match = need(call.ctx.matches, "a match service").start(call.body());
  const std::string location = "/api/matches/" + match.at("id").dump();
  return {201, std::move(match), location};
}

// The query of an export for the store: without "format" (negotiate() has read it); a CSV is
// every row, so it takes no page_size or page_token.
api::QueryParams export_query(const Call& call, Format format) {
  api::QueryParams query = call.query;
  query.erase("format");
  if (format == Format::kCsv) {
    for (const char* name : {"page_size", "page_token"}) {
      if (query.contains(name)) {
        throw api::FieldError(name, "the CSV holds every row, not a page: leave it out");
      }
    }
  }
  return query;
}

Reply csv_reply(std::string text, const std::string& filename) {
  Reply reply;
  reply.content_type = "text/csv; charset=utf-8";
  reply.text = std::move(text);
  reply.disposition = attachment(filename);
  return reply;
}

Reply list_matches(const Call& call) {
  auto& store = need(call.ctx.store, "a store");
  const Format format = negotiate(call.req, call.query);
  const store::MatchFilter filter = api::decode_match_filter(export_query(call, format));
  if (format == Format::kCsv) {
    return csv_reply(api::matches_csv(api::store_call([&] { return store.matches(filter); })),
                     "matches.csv");
  }
  return {200, api::store_call([&] { return api::encode_match_page(store.list_matches(filter)); }),
          {}};
}

Reply get_match(const Call& call) {
  call.allow_query({});
  const auto id = path_id(call, "match");
  return {200, api::match_json(need(call.ctx.store, "a store"), id), {}};
}

Reply list_rallies(const Call& call) {
  const auto id = path_id(call, "match");
  auto& store = need(call.ctx.store, "a store");
  const store::PageRequest page = api::decode_page(call.query);
  return {200,
          api::store_call([&] { return api::encode_rally_page(store.list_rallies(id, page)); }),
          {}};
}

// An export of one match's or session's rows: a page of JSON (`page_json(PageRequest)`), or as
// CSV every row (`all_csv()`), downloaded as `filename`.
template <class PageJson, class AllCsv>
Reply paged_or_csv(const Call& call, PageJson page_json, AllCsv all_csv,
                   const std::string& filename) {
  const Format format = negotiate(call.req, call.query);
  const store::PageRequest page = api::decode_page(export_query(call, format));
  if (format == Format::kCsv) return csv_reply(all_csv(), filename);
  return {200, page_json(page), {}};
}

Reply list_strikes(const Call& call) {
  const auto id = path_id(call, "match");
  auto& store = need(call.ctx.store, "a store");
  return paged_or_csv(
      call,
      [&](const store::PageRequest& p) {
        return api::store_call([&] { return api::encode_strike_page(store.list_strikes(id, p)); });
      },
      [&] { return api::strikes_csv(api::store_call([&] { return store.strikes(id); })); },
      "match-" + std::to_string(id) + "-strikes.csv");
}

// The match's stored event stream (issue 18, Replay): pages of the envelopes its watchers got;
// ?rally=N: that rally's only.
Reply list_events(const Call& call) {
  const auto id = path_id(call, "match");
  auto& store = need(call.ctx.store, "a store");
  api::QueryParams query = call.query;
  std::optional<int> rally;
  if (const auto it = query.find("rally"); it != query.end()) {
    rally = api::decode_rally_index(it->second);
    query.erase(it);
  }
  const store::PageRequest page = api::decode_page(query);
  return {200, api::store_call([&] { return api::encode_event_page(store.list_events(id, page, rally)); }),
          {}};
}

Reply stop_match(const Call& call) {
  call.allow_query({});
  const auto id = path_id(call, "match");
  auto& store = need(call.ctx.store, "a store");
  need(call.ctx.matches, "a match service").stop(id);
  return {200, api::match_json(store, id), {}};
}

Reply start_training(const Call& call) {
  call.allow_query({});
  json session = need(call.ctx.training, "a training service").start(call.body());
  const std::string location = "/api/training-sessions/" + session.at("id").dump();
  return {201, std::move(session), location};
}

Reply list_training(const Call& call) {
  auto& store = need(call.ctx.store, "a store");
  const store::PageRequest page = api::decode_page(call.query);
  return {200, api::store_call([&] {
            return api::encode_training_session_page(store.list_training_sessions(page));
          }),
          {}};
}

Reply get_training(const Call& call) {
  call.allow_query({});
  const auto id = path_id(call, "training session");
  if (call.ctx.training != nullptr) return {200, call.ctx.training->get(id), {}};
  return {200, api::training_session_json(need(call.ctx.store, "a store"), id), {}};
}

Reply list_training_balls(const Call& call) {
  const auto id = path_id(call, "training session");
  auto& store = need(call.ctx.store, "a store");
  return paged_or_csv(
      call,
      [&](const store::PageRequest& p) {
        return api::store_call(
            [&] { return api::encode_training_ball_page(store.list_training_balls(id, p)); });
      },
      [&] {
        return api::training_balls_csv(api::store_call([&] { return store.training_balls(id); }));
      },
      "training-session-" + std::to_string(id) + "-balls.csv");
}

Reply stats(const Call& call) {
  auto& store = need(call.ctx.store, "a store");
  return {200, api::stats_json(store, api::decode_stats_query(call.query)), {}};
}

const char* const kPageSize =
    R"({"type": "integer", "minimum": 1, "maximum": 200, "default": 50})";
const char* const kPageToken = R"({"type": "string"})";

std::vector<Route> build_routes() {
  using bhttp::verb;
  std::vector<QueryDoc> page = {
      {"page_size", kPageSize, "entries per page"},
      {"page_token", kPageToken, "the previous page's next_page_token"}};
  std::vector<QueryDoc> match_filter = {
      {"strategy", R"({"type": "string"})", "only matches of this strategy"},
      {"opponent", R"({"type": "string"})", "only matches against this opponent (a name)"},
      {"result", R"({"type": "string", "enum": "@match_result"})", "finished matches won or lost"},
      {"status", R"({"type": "string", "enum": "@match_status"})",
       "only matches with this status"},
      {"from", R"({"type": "string"})", "started at or after (ISO 8601 date or UTC time)"},
      {"to", R"({"type": "string"})", "started at or before (ISO 8601 date or UTC time)"}};
  match_filter.insert(match_filter.end(), page.begin(), page.end());
  const QueryDoc format = {"format", R"({"type": "string", "enum": ["json", "csv"]})",
                           "csv: the same as Accept: text/csv (for a link, which cannot set "
                           "Accept); json: JSON whatever Accept says"};
  match_filter.push_back(format);
  std::vector<QueryDoc> event_page = page;
  event_page.push_back({"rally", R"({"type": "integer", "minimum": 0})",
                        "only this rally's events (and the game_over it ended a game with)"});
  std::vector<QueryDoc> export_page = page;
  export_page.push_back(format);
  return {
      {verb::get, "/api/health", false, health,
       {"getHealth", "The server's health", "", "Health", 200, {}}},
      {verb::get, "/api/openapi.json", false, openapi,
       {"getOpenApi", "This OpenAPI 3.1 document", "", "OpenApiDocument", 200, {}}},
      {verb::get, "/api/asyncapi.json", false, asyncapi,
       {"getAsyncApi", "The AsyncAPI 3.0 document of the WebSocket /ws", "", "AsyncApiDocument",
        200, {}}},
      {verb::post, "/api/plan", false, plan,
       {"plan", "Plan one strike (the `pingpong plan` request and answer)", "PlanRequest",
        "PlanAnswer", 200, {}},
       true},
      {verb::post, "/api/simulate", false, simulate,
       {"simulate", "Fly one ball (the `pingpong simulate` request and answer)",
        "SimulateRequest", "SimulateAnswer", 200, {}},
       true},
      {verb::get, "/api/robots", false, list_robots,
       {"listRobots", "The named robots, each with its full description, and the defaults", "",
        "RobotList", 200, {}}},
      {verb::get, "/api/strategies", false, list_strategies,
       {"listStrategies", "Every strategy with its parameter schema and configuration", "",
        "StrategyList", 200, {}}},
      {verb::get, "/api/strategies/{name}", false, get_strategy,
       {"getStrategy", "One strategy: parameter schema and current configuration", "",
        "Strategy", 200, {}, "", true}},
      {verb::put, "/api/strategies/{name}/config", true, put_strategy_config,
       {"putStrategyConfig", "Set a strategy's configuration (kept in the store)",
        "StrategyConfig", "Strategy", 200, {}, "", true}},
      {verb::get, "/api/objectives", false, get_objectives,
       {"getObjectives", "The coach's objective terms", "", "Objectives", 200, {}, "", true}},
      {verb::put, "/api/objectives", true, put_objectives,
       {"putObjectives", "Set the coach's objective terms (at most 16)", "ObjectivesRequest",
        "Objectives", 200, {}, "", true}},
      {verb::post, "/api/matches", true, start_match,
       {"startMatch", "Start a match", "MatchRequest", "Match", 201, {}}},
      {verb::get, "/api/matches", false, list_matches,
       {"listMatches", "Matches, newest first", "", "MatchList", 200, match_filter,
        "every match the filters keep (not paged: page_size and page_token are refused), a "
        "header row then a match a row"}},
      {verb::get, "/api/matches/{id}", false, get_match,
       {"getMatch", "One match with its games", "", "MatchDetail", 200, {}}},
      {verb::get, "/api/matches/{id}/rallies", false, list_rallies,
       {"listRallies", "A match's rallies, oldest first", "", "RallyList", 200, page}},
      {verb::get, "/api/matches/{id}/strikes", false, list_strikes,
       {"listStrikes", "A match's robot strikes, oldest first (by rally, then strike)", "",
        "StrikeList", 200, export_page,
        "every robot strike of the match (not paged: page_size and page_token are refused), "
        "a header row then a strike a row"}},
      {verb::get, "/api/matches/{id}/events", false, list_events,
       {"listMatchEvents",
        "A match's stored events, oldest first: the WebSocket envelopes its watchers got, with "
        "their seq",
        "", "EventList", 200, event_page}},
      {verb::post, "/api/matches/{id}/stop", true, stop_match,
       {"stopMatch", "Stop a running match (409 unless running)", "", "MatchDetail", 200, {}}},
      {verb::post, "/api/training-sessions", true, start_training,
       {"startTrainingSession", "Start a training drill in the background", "TrainingRequest",
        "TrainingSessionDetail", 201, {}}},
      {verb::get, "/api/training-sessions", false, list_training,
       {"listTrainingSessions", "Training sessions, newest first (without balls)", "",
        "TrainingSessionList", 200, page}},
      {verb::get, "/api/training-sessions/{id}", false, get_training,
       {"getTrainingSession", "One training session with its balls", "",
        "TrainingSessionDetail", 200, {}}},
      {verb::get, "/api/training-sessions/{id}/balls", false, list_training_balls,
       {"listTrainingBalls", "A training session's balls by index (none while it runs)", "",
        "TrainingBallList", 200, export_page,
        "every ball of the session (not paged: page_size and page_token are refused), a "
        "header row then a ball a row"}},
      {verb::get, "/api/stats", false, stats,
       {"getStats",
        "Aggregates by strategy and by opponent",
        "",
        "StatsAnswer",
        200,
        {{"by", R"({"type": "string", "enum": ["strategy", "opponent"]})",
          "only one of the two groupings (default: both)"},
         {"from", R"({"type": "string"})",
          "only matches started at or after (ISO 8601 date or UTC time)"},
         {"to", R"({"type": "string"})",
          "only matches started at or before (ISO 8601 date or UTC time)"}}}},
  };
}

}  // namespace

const std::vector<Route>& routes() {
  static const std::vector<Route> table = build_routes();
  return table;
}

}  // namespace pingpong::http
