// The match and training services and the settings, over a real temp-file Store.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "server/api/errors.hpp"
#include "server/api/history_api.hpp"
#include "server/api/history_query.hpp"
#include "server/api/robot_api.hpp"
#include "server/service/match_service.hpp"
#include "server/service/settings.hpp"
#include "server/service/training_service.hpp"
#include "server/store/database/sqlite.hpp"
#include "server/store/store.hpp"
#include "server/hub/hub.hpp"
#include "tests/server/ws/recorder.hpp"
#include "tests/support/field_error.hpp"

namespace pingpong {
namespace {

using api::json;
using std::chrono::steady_clock;
using testing::has_type;
using testing::Recorder;

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = std::filesystem::temp_directory_path() /
           ("pingpong_service_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(dir_);
    store_ = store::Store::open(dir_ / "test.db");
    settings_ = std::make_unique<service::Settings>(store_.get());
    recorder_ = std::make_shared<Recorder>();
    hub_.subscribe_all(recorder_);
  }
  void TearDown() override {
    matches_.reset();
    training_.reset();
    settings_.reset();
    store_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  service::MatchService& matches(service::MatchServiceOptions options = {}) {
    if (!matches_) {
      if (options.workers == 0) options.workers = 2;
      matches_ = std::make_unique<service::MatchService>(*store_, *settings_, &hub_, options);
    }
    return *matches_;
  }
  static std::int64_t id_of(const json& match) { return match.at("id").get<std::int64_t>(); }

  std::filesystem::path dir_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<service::Settings> settings_;
  hub::Hub hub_;
  std::shared_ptr<Recorder> recorder_;
  std::unique_ptr<service::MatchService> matches_;
  std::unique_ptr<service::TrainingService> training_;
};

// Every event of a match: seq 0, 1, … without gaps; match_started first, match_over last.
void expect_event_stream(const std::vector<json>& events, std::int64_t id) {
  ASSERT_GE(events.size(), 3u);
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].at("seq").get<std::uint64_t>(), i) << events[i].at("type");
    EXPECT_EQ(events[i].at("match").get<std::int64_t>(), id);
    EXPECT_TRUE(events[i].contains("payload"));
  }
  EXPECT_EQ(events.front().at("type"), "match_started");
  EXPECT_EQ(events.back().at("type"), "match_over");
  for (std::size_t i = 1; i + 1 < events.size(); ++i) {
    EXPECT_NE(events[i].at("type"), "match_over");
    EXPECT_NE(events[i].at("type"), "match_started");
  }
}

TEST_F(ServiceTest, FastMatchPublishesEveryEventInOrderEndingWithMatchOver) {
  const json match = matches().start(
      json{{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 1}, {"seed", 3}});
  EXPECT_EQ(match.at("status"), "running");
  EXPECT_EQ(match.at("strategy"), "corner");
  EXPECT_EQ(match.at("best_of"), 1);
  EXPECT_EQ(match.at("seed"), 3);
  EXPECT_EQ(match.at("pace"), "fast");
  const std::int64_t id = id_of(match);
  matches().wait_idle();
  EXPECT_EQ(matches().running(), 0);
  const auto events = recorder_->events(id);
  expect_event_stream(events, id);
  const json& over = events.back().at("payload");
  EXPECT_EQ(over.at("status"), "finished");
  EXPECT_EQ(over.at("id"), id);
  EXPECT_TRUE(over.at("event_hash").is_string());
  EXPECT_FALSE(over.contains("games_detail"));

  int rallies = 0, points = 0, planned = 0, executed = 0, games = 0;
  for (const auto& e : events) {
    const std::string type = e.at("type");
    if (type == "rally_started") {
      EXPECT_EQ(e.at("payload").at("rally"), rallies);
      ++rallies;
    }
    if (type == "point") ++points;
    if (type == "game_over") ++games;
    if (type == "strike_executed") ++executed;
    if (type == "strike_planned") {
      ++planned;
      const json& p = e.at("payload");
      EXPECT_TRUE(p.at("plan_time").get<double>() > 0.0) << "plan_time measured by the clock";
      if (p.at("feasible").get<bool>()) {
        EXPECT_GE(p.at("predicted_path").size(), 2u);
        EXPECT_EQ(p.at("predicted_landing").size(), 2u);
        EXPECT_EQ(p.at("contact_point").size(), 3u);
      }
    }
  }
  EXPECT_EQ(rallies, over.at("rallies").get<int>());
  EXPECT_EQ(points, rallies);
  EXPECT_EQ(games, 1);
  EXPECT_GT(planned, 0);
  EXPECT_GT(executed, 0);
  const json stored = api::match_json(*store_, id);
  EXPECT_EQ(stored.at("status"), "finished");
  EXPECT_EQ(stored.at("event_hash"), over.at("event_hash"));
}

// A match whose rally cannot be written (here a trigger refuses the third; in play, a database
// away past --db-outage-wait) fails there, aborted (issue 20). Its watchers got the rally's
// envelopes up to its point, which is not announced (not committed), and the match_over takes
// the point's seq: the stream sent has no gap, and the stored one is the same, the failed
// rally's envelopes included, so that nothing a watcher got is lost.
TEST_F(ServiceTest, AMatchWhoseRallyFailsStoresTheStreamItsWatchersGotWithoutAGap) {
  {
    auto raw = store::database::open_sqlite((dir_ / "test.db").string(),
                                            store::database::SqliteMode::kReadWrite,
                                            std::chrono::milliseconds(2000));
    raw->exec(
        "CREATE TRIGGER no_rally_2 BEFORE INSERT ON rallies WHEN NEW.idx = 2 BEGIN "
        "SELECT RAISE(ABORT, 'rally refused by the test'); END");
  }
  const json match = matches().start(
      json{{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 3}, {"seed", 3}});
  const std::int64_t id = id_of(match);
  matches().wait_idle();
  const auto events = recorder_->events(id);
  expect_event_stream(events, id);
  EXPECT_EQ(events.back().at("payload").at("status"), "aborted");
  int points = 0;
  for (const auto& e : events) points += e.at("type") == "point" ? 1 : 0;
  EXPECT_EQ(points, 2) << "the failed rally's point was announced";
  ASSERT_TRUE(has_type(events, "rally_started"));
  std::vector<std::int64_t> sent, stored;
  for (const auto& e : events) sent.push_back(e.at("seq").get<std::int64_t>());
  for (std::int64_t after = -1;;) {  // every page
    const store::EventPage page = store_->list_events_after(id, after, 200);
    for (const auto& part : page.records) {
      for (const auto& e : json::parse(part.envelopes)) {
        const auto seq = e.at("seq").get<std::int64_t>();
        if (seq > after && seq <= page.last_seq) stored.push_back(seq);
      }
    }
    if (!page.next_page_token) break;
    after = page.last_seq;
  }
  EXPECT_EQ(stored, sent) << "the stored stream";
  EXPECT_EQ(store_->last_event_seq(id), sent.back());
  EXPECT_EQ(api::match_json(*store_, id).at("rallies"), 2);
}

// The match's robot (default: the wrist) is announced in match_started and stored; every
// strike_planned event's racket angles are the stored strike's, and strike_executed carries the
// face as executed.
TEST_F(ServiceTest, AMatchsRobotIsAnnouncedAndStoredWithEachStrikesAngles) {
  const json described = json::parse(R"({"base": "wrist", "name": "narrow",
      "wrist": {"yaw": {"limit": 0.2}, "pitch": {"limit": 0.15}}})");
  const json wrist_match = matches().start(
      json{{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 1}, {"seed", 4}});
  const json narrow_match = matches().start(json{{"strategy", "corner"}, {"opponent", "beginner"},
                                                 {"best_of", 1}, {"seed", 4},
                                                 {"robot", described}});
  matches().wait_idle();
  EXPECT_EQ(wrist_match.at("robot"), api::encode_robot(api::named_robot("wrist")));
  EXPECT_EQ(narrow_match.at("robot"), api::encode_robot(api::decode_robot(described)));
  for (const json* m : {&wrist_match, &narrow_match}) {
    const std::int64_t id = id_of(*m);
    const double yaw_limit = m->at("robot").at("wrist").at("yaw").at("limit").get<double>();
    const double pitch_limit = m->at("robot").at("wrist").at("pitch").at("limit").get<double>();
    const auto events = recorder_->events(id);
    expect_event_stream(events, id);
    EXPECT_EQ(events.front().at("payload").at("robot"), m->at("robot"));
    std::vector<json> planned;
    int executed = 0;
    for (const auto& e : events) {
      const json& p = e.at("payload");
      if (e.at("type") == "strike_planned") planned.push_back(p.at("racket_angles"));
      if (e.at("type") == "strike_executed") {
        ++executed;
        const double yaw = p.at("racket_angles")[0].get<double>();
        const double pitch = p.at("racket_angles")[1].get<double>();
        const json& n = p.at("racket_normal");
        EXPECT_NEAR(n[0].get<double>(), std::sin(yaw) * std::cos(pitch), 1e-15);
        EXPECT_NEAR(n[1].get<double>(), std::cos(yaw) * std::cos(pitch), 1e-15);
        EXPECT_NEAR(n[2].get<double>(), std::sin(pitch), 1e-15);
      }
    }
    EXPECT_GT(executed, 0);
    const json stored = api::match_json(*store_, id, true);
    EXPECT_EQ(stored.at("robot"), m->at("robot"));
    std::vector<json> stored_angles;
    int tilted = 0;
    for (const auto& rally : stored.at("rallies_detail")) {
      for (const auto& st : rally.at("strikes")) {
        stored_angles.push_back(st.at("racket_angles"));
        const double yaw = st.at("racket_angles")[0].get<double>();
        const double pitch = st.at("racket_angles")[1].get<double>();
        if (!st.at("feasible").get<bool>()) continue;
        EXPECT_LE(std::abs(yaw), yaw_limit + 1e-12);
        EXPECT_LE(std::abs(pitch), pitch_limit + 1e-12);
        if (yaw != 0.0 || pitch != 0.0) ++tilted;
      }
    }
    EXPECT_EQ(stored_angles, planned);
    EXPECT_GT(tilted, 0);
  }
}

TEST_F(ServiceTest, SameSeedSameMatchAndEvents) {
  const json request{{"strategy", "random"}, {"opponent", "intermediate"}, {"best_of", 1},
                     {"seed", 11}};
  const auto a = id_of(matches().start(request));
  const auto b = id_of(matches().start(request));
  matches().wait_idle();
  const auto ea = recorder_->events(a), eb = recorder_->events(b);
  ASSERT_EQ(ea.size(), eb.size());
  EXPECT_EQ(ea.back().at("payload").at("event_hash"), eb.back().at("payload").at("event_hash"));
  // The two matches served from one book (the service's shelf). A third, after the book has
  // their serves, plays them from it, as the first did while it filled the book.
  EXPECT_EQ(matches().serve_shelf().size(), 1u);
  const auto c = id_of(matches().start(request));
  matches().wait_idle();
  EXPECT_EQ(recorder_->events(c).back().at("payload").at("event_hash"),
            ea.back().at("payload").at("event_hash"));
  EXPECT_EQ(matches().serve_shelf().size(), 1u);
  json other = request;
  other["preset"] = "paper";
  matches().start(other);
  matches().wait_idle();
  EXPECT_EQ(matches().serve_shelf().size(), 2u);
  std::set<std::pair<int, int>> strikes;
  for (const auto& e : ea) {
    if (e.at("type") != "strike_planned") continue;
    const auto key = std::make_pair(e.at("payload").at("rally").get<int>(),
                                    e.at("payload").at("strike").get<int>());
    EXPECT_TRUE(strikes.insert(key).second)
        << "strike " << key.second << " of rally " << key.first << " planned twice";
  }
  for (std::size_t i = 1; i + 1 < ea.size(); ++i) {
    json pa = ea[i].at("payload"), pb = eb[i].at("payload");
    if (ea[i].at("type") == "strike_planned") {
      pa.erase("plan_time");
      pb.erase("plan_time");
    }
    EXPECT_EQ(pa, pb) << ea[i].at("type");
  }
}

TEST_F(ServiceTest, SeedDrawnWhenAbsentAndReported) {
  const json m = matches().start(json{{"strategy", "corner"}, {"opponent", "beginner"},
                                      {"best_of", 1}});
  EXPECT_TRUE(m.at("seed").is_number_integer());
  matches().wait_idle();
}

TEST_F(ServiceTest, RealtimeMatchIsPacedAndStopInterruptsPromptly) {
  const json m = matches().start(json{{"strategy", "corner"}, {"opponent", "beginner"},
                                      {"best_of", 5}, {"seed", 5}, {"pace", "realtime"}});
  const auto id = id_of(m);
  EXPECT_EQ(m.at("pace"), "realtime");
  // Paced: the first rally's ball flights take real time, so after 1.5 s the match is far from
  // over and fewer than two rallies have been played.
  ASSERT_TRUE(recorder_->wait_for(id, [](const std::vector<json>& ev) { return has_type(ev, "ball_incoming"); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  int rallies = 0;
  for (const auto& e : recorder_->events(id)) rallies += e.at("type") == "rally_started" ? 1 : 0;
  EXPECT_LE(rallies, 2);
  EXPECT_TRUE(matches().is_running(id));
  const auto t0 = steady_clock::now();
  matches().stop(id);
  const double took = std::chrono::duration<double>(steady_clock::now() - t0).count();
  EXPECT_LT(took, 0.5) << "stop must cut the pacing sleep short";
  EXPECT_EQ(store_->match_status(id), "stopped");
  EXPECT_FALSE(matches().is_running(id));
  const auto events = recorder_->events(id);
  expect_event_stream(events, id);
  EXPECT_EQ(events.back().at("payload").at("status"), "stopped");
  // A stopped match is no longer running: 409; an unknown one: 404.
  try {
    matches().stop(id);
    ADD_FAILURE() << "no error";
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 409);
  }
  try {
    matches().stop(999999);
    ADD_FAILURE() << "no error";
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 404);
  }
}

// A paced match slow enough to change things mid-way (sleeps scaled down).
service::MatchServiceOptions scaled(double scale) {
  service::MatchServiceOptions o;
  o.workers = 2;
  o.time_scale = scale;
  return o;
}

TEST_F(ServiceTest, SetObjectivesAppliesFromTheNextRally) {
  auto& svc = matches(scaled(0.05));
  const auto id = id_of(svc.start(json{{"strategy", "corner"}, {"opponent", "beginner"},
                                       {"best_of", 3}, {"seed", 8}, {"pace", "realtime"}}));
  ASSERT_TRUE(recorder_->wait_for(id, [](const std::vector<json>& ev) {
    int n = 0;
    for (const auto& e : ev) n += e.at("type") == "rally_started" ? 1 : 0;
    return n >= 2;
  }));
  const json objectives{{"objectives", json::array({json{{"quantity", "max_height"},
                                                         {"goal", "min"},
                                                         {"weight", 0.75}}})}};
  const int from = svc.set_objectives(id, objectives);
  EXPECT_GE(from, 2);
  ASSERT_TRUE(recorder_->wait_for(id, [from](const std::vector<json>& ev) {
    for (const auto& e : ev) {
      if (e.at("type") == "rally_started" && e.at("payload").at("rally").get<int>() > from + 1) {
        return true;
      }
      if (e.at("type") == "match_over") return true;
    }
    return false;
  }));
  svc.stop(id);
  const auto events = recorder_->events(id);
  expect_event_stream(events, id);
  bool changed = false;
  int with_term_before = 0, with_term_after = 0, planned_after = 0;
  int rally = -1;
  for (const auto& e : events) {
    const std::string type = e.at("type");
    if (type == "objectives_changed") {
      changed = true;
      EXPECT_EQ(e.at("payload").at("from_rally"), from);
      EXPECT_EQ(e.at("payload").at("objectives").size(), 1u);
      EXPECT_EQ(rally, from - 1) << "announced before the rally it applies from";
    }
    if (type == "rally_started") rally = e.at("payload").at("rally").get<int>();
    if (type == "strike_planned") {
      bool has = false;
      for (const auto& o : e.at("payload").at("objectives")) {
        has = has || (o.at("quantity") == "max_height" && o.at("goal") == "min" &&
                      o.at("weight") == 0.75);
      }
      if (rally < from) with_term_before += has ? 1 : 0;
      if (rally >= from) {
        ++planned_after;
        with_term_after += has ? 1 : 0;
      }
    }
  }
  EXPECT_TRUE(changed);
  EXPECT_EQ(with_term_before, 0);
  EXPECT_GT(planned_after, 0);
  EXPECT_EQ(with_term_after, planned_after);
}

TEST_F(ServiceTest, SetStrategyAppliesFromTheNextRallyAndValidates) {
  auto& svc = matches(scaled(0.05));
  const auto id = id_of(svc.start(json{{"strategy", "corner"}, {"opponent", "beginner"},
                                       {"best_of", 3}, {"seed", 9}, {"pace", "realtime"}}));
  ASSERT_TRUE(recorder_->wait_for(id, [](const std::vector<json>& ev) { return has_type(ev, "rally_started"); }));
  testing::expect_field_error([&](const json& p) { svc.set_strategy(id, p); },
                              json{{"strategy", "nope"}}, "payload.strategy", "unknown strategy");
  testing::expect_field_error([&](const json& p) { svc.set_strategy(id, p); },
                              json{{"strategy", "corner"}, {"params", {{"bogus", 1}}}},
                              "payload.params.bogus", "unknown parameter");
  testing::expect_field_error([&](const json& p) { svc.set_objectives(id, p); },
                              json{{"objectives", json::array({json{{"quantity", "x"},
                                                                    {"weight", 1}}})}},
                              "payload.objectives[0].quantity", "bad quantity");
  const int from = svc.set_strategy(id, json{{"strategy", "spin-heavy"}});
  ASSERT_TRUE(recorder_->wait_for(id, [](const std::vector<json>& ev) { return has_type(ev, "strategy_changed"); }));
  svc.stop(id);
  for (const auto& e : recorder_->events(id)) {
    if (e.at("type") == "strategy_changed") {
      EXPECT_EQ(e.at("payload").at("from_rally"), from);
      EXPECT_EQ(e.at("payload").at("strategy"), "spin-heavy");
      EXPECT_TRUE(e.at("payload").at("params").is_object());
    }
  }
  try {
    svc.set_strategy(id, json{{"strategy", "corner"}});
    ADD_FAILURE() << "no error";
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 409);
  }
}

// Attribution (issue 18, schema/NNNN_attribution.sql): the strategy and objectives set mid-match
// (as the WebSocket's coach commands do) are what the stored rallies say played them, as the
// strategy_changed event announced, and /api/stats counts the rallies and strikes under them.
TEST_F(ServiceTest, RalliesAfterAMidMatchSetStrategyAreAttributedToIt) {
  auto& svc = matches(scaled(0.05));
  // Until rally `index` has started (every rally before it is stored) or the match is over.
  const auto wait_for_rally = [&](std::int64_t match, int index) {
    return recorder_->wait_for(match, [index](const std::vector<json>& ev) {
      for (const auto& e : ev) {
        if (e.at("type") == "match_over") return true;
        if (e.at("type") == "rally_started" && e.at("payload").at("rally").get<int>() >= index) {
          return true;
        }
      }
      return false;
    });
  };
  const json started = svc.start(json{{"strategy", "corner"},
                                      {"opponent", "beginner"},
                                      {"best_of", 5},
                                      {"seed", 9},
                                      {"pace", "realtime"}});
  const auto id = started.at("id").get<std::int64_t>();
  ASSERT_TRUE(wait_for_rally(id, 1));
  const json spin = json::array({{{"quantity", "spin"}, {"goal", "max"}, {"weight", 0.5}}});
  const int objectives_from = svc.set_objectives(id, json{{"objectives", spin}});
  const int from = svc.set_strategy(id, json{{"strategy", "spin-heavy"}});
  EXPECT_EQ(from, objectives_from);
  ASSERT_TRUE(wait_for_rally(id, from + 2));
  svc.stop(id);

  json changed;
  for (const auto& e : recorder_->events(id)) {
    if (e.at("type") == "strategy_changed") changed = e.at("payload");
  }
  ASSERT_TRUE(changed.is_object()) << "no strategy_changed event";
  ASSERT_EQ(changed.at("from_rally"), from);

  const json match = api::match_json(*store_, id, true);
  const json& rallies = match.at("rallies_detail");
  ASSERT_GE(static_cast<int>(rallies.size()), from + 1) << "no rally played after the change";
  int corner_rallies = 0, spin_rallies = 0;
  for (const json& r : rallies) {
    const int index = r.at("index").get<int>();
    if (index < from) {
      ++corner_rallies;
      EXPECT_EQ(r.at("strategy"), "corner") << "rally " << index;
      EXPECT_EQ(r.at("params"), started.at("params")) << "rally " << index;
      EXPECT_EQ(r.at("objectives"), json::array()) << "rally " << index;
    } else {
      ++spin_rallies;
      EXPECT_EQ(r.at("strategy"), "spin-heavy") << "rally " << index;
      EXPECT_EQ(r.at("params"), changed.at("params")) << "rally " << index;
      EXPECT_EQ(r.at("objectives"), spin) << "rally " << index;
    }
  }
  EXPECT_GT(corner_rallies, 0);
  EXPECT_GT(spin_rallies, 0);
  EXPECT_EQ(match.at("strategy"), "corner");  // the match keeps its starting strategy

  // /api/stats: the rallies under the strategy that played them, the match under corner.
  const json stats = api::stats_json(*store_, api::decode_stats_query({{"by", "strategy"}}));
  const auto& by = stats.at("by_strategy");
  ASSERT_EQ(by.size(), 2u);
  EXPECT_EQ(by[0].at("key"), "corner");  // sorted by key
  EXPECT_EQ(by[1].at("key"), "spin-heavy");
  EXPECT_EQ(by[0].at("matches"), 1);
  EXPECT_EQ(by[1].at("matches"), 0);
  const auto rallies_of = [](const json& s) {
    int n = 0;
    for (const json& h : s.at("rally_length_histogram")) n += h.at("rallies").get<int>();
    return n;
  };
  EXPECT_EQ(rallies_of(by[0]), corner_rallies);
  EXPECT_EQ(rallies_of(by[1]), spin_rallies);
  // The executed returns (not serves) of each strategy's stored rallies.
  int corner_strikes = 0, spin_strikes = 0;
  for (const json& r : rallies) {
    for (const json& k : r.at("strikes")) {
      if (k.at("serve").get<bool>() || !k.at("feasible").get<bool>() || k.at("hit").is_null()) {
        continue;
      }
      ++(r.at("index").get<int>() < from ? corner_strikes : spin_strikes);
    }
  }
  EXPECT_EQ(by[0].at("robot_strikes"), corner_strikes);
  EXPECT_EQ(by[1].at("robot_strikes"), spin_strikes);
}

TEST_F(ServiceTest, BadMatchRequestsNameTheField) {
  auto& svc = matches();
  auto start = [&](const json& r) { svc.start(r); };
  const json good{{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 1}};
  auto with = [&](const std::string& key, json value) {
    json r = good;
    r[key] = std::move(value);
    return r;
  };
  testing::expect_field_error(start, with("strategy", "nope"), "strategy", "unknown strategy");
  testing::expect_field_error(start, with("strategy", 3), "strategy", "strategy not a string");
  testing::expect_field_error(start, with("opponent", "grandmaster"), "opponent",
                              "unknown opponent");
  testing::expect_field_error(start, with("best_of", 4), "best_of", "best_of 4");
  testing::expect_field_error(start, with("best_of", "5"), "best_of", "best_of a string");
  testing::expect_field_error(start, with("pace", "slow"), "pace", "pace slow");
  testing::expect_field_error(start, with("pace", 1), "pace", "pace a number");
  testing::expect_field_error(start, with("seed", -1), "seed", "negative seed");
  testing::expect_field_error(start, with("seed", "x"), "seed", "seed a string");
  testing::expect_field_error(start, with("preset", "fastest"), "preset", "bad preset");
  testing::expect_field_error(start, with("params", json{{"bogus", 1}}), "params.bogus",
                              "unknown parameter");
  testing::expect_field_error(start, with("colour", "red"), "colour", "unknown member");
  json no_strategy = good;
  no_strategy.erase("strategy");
  testing::expect_field_error(start, no_strategy, "strategy", "strategy missing");
  testing::expect_field_error(start, json::array(), "request", "not an object");
  EXPECT_EQ(svc.running(), 0) << "nothing started";
  EXPECT_EQ(store_->count_matches("running"), 0);
}

TEST_F(ServiceTest, ShutdownStopsRunningMatchesAndMarksThemStopped) {
  auto& svc = matches();
  const auto a = id_of(svc.start(json{{"strategy", "corner"}, {"opponent", "beginner"},
                                      {"seed", 1}, {"pace", "realtime"}}));
  const auto b = id_of(svc.start(json{{"strategy", "random"}, {"opponent", "advanced"},
                                      {"seed", 2}, {"pace", "realtime"}}));
  ASSERT_TRUE(recorder_->wait_for(a, [](const std::vector<json>& ev) { return has_type(ev, "ball_incoming"); }));
  // Each match stops at its next stroke (MatchObserver::stop_now; match_test's
  // StopNowEndsTheMatchMidRallyUnscored proves the "one stroke"), not after its paced rallies,
  // which take minutes. The bound is that, with room for a sanitizer build on a busy machine:
  // one camera-sensed stroke there takes up to about a second.
  const auto t0 = steady_clock::now();
  svc.stop_all_and_wait();
  EXPECT_LT(std::chrono::duration<double>(steady_clock::now() - t0).count(), 5.0);
  EXPECT_EQ(store_->match_status(a), "stopped");
  EXPECT_EQ(store_->match_status(b), "stopped");
  EXPECT_EQ(svc.running(), 0);
  try {
    svc.start(json{{"strategy", "corner"}, {"opponent", "beginner"}});
    ADD_FAILURE() << "started after shutdown";
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 503);
  }
}

TEST_F(ServiceTest, FullQueueIsRefusedWith503) {
  service::MatchServiceOptions o;
  o.workers = 1;
  o.max_queued = 1;
  auto& svc = matches(o);
  const json paced{{"strategy", "corner"}, {"opponent", "beginner"}, {"pace", "realtime"}};
  const auto a = id_of(svc.start(paced));
  ASSERT_TRUE(recorder_->wait_for(a, [](const std::vector<json>& ev) { return has_type(ev, "match_started"); }));
  const auto b = id_of(svc.start(paced));  // queued
  try {
    svc.start(paced);
    ADD_FAILURE() << "a third match was accepted";
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 503);
  }
  svc.stop(b);  // stopped while queued: never played
  EXPECT_EQ(store_->match_status(b), "stopped");
  const auto eb = recorder_->events(b);
  ASSERT_EQ(eb.size(), 1u);
  EXPECT_EQ(eb[0].at("type"), "match_over");
  svc.stop(a);
  EXPECT_EQ(store_->match_status(a), "stopped");
}

TEST_F(ServiceTest, SettingsKeepObjectivesAndStrategyConfigsInTheStore) {
  auto& s = *settings_;
  EXPECT_EQ(s.objectives().at("objectives"), json::array());
  const json body{{"objectives", json::array({json{{"quantity", "landing_speed"},
                                                   {"goal", "max"},
                                                   {"weight", 0.5}}})}};
  const json answer = s.put_objectives(body);
  EXPECT_EQ(answer.at("objectives"), body.at("objectives"));
  EXPECT_TRUE(answer.at("updated_at").is_string());
  ASSERT_EQ(s.objective_terms().size(), 1u);
  auto put = [&](const json& b) { s.put_objectives(b); };
  json many = json::array();
  for (int i = 0; i < 17; ++i) many.push_back(json{{"quantity", "spin"}, {"weight", 0.1}});
  testing::expect_field_error(put, json{{"objectives", many}}, "objectives", "17 terms");
  testing::expect_field_error(
      put, json{{"objectives", json::array({json{{"quantity", "spin"}, {"weight", -1}}})}},
      "objectives[0].weight", "negative weight");
  testing::expect_field_error(put, json{{"objectives", 3}}, "objectives", "not an array");

  const json strategy = s.strategy("corner");
  EXPECT_EQ(strategy.at("name"), "corner");
  ASSERT_FALSE(strategy.at("parameters").empty());
  const json& p0 = strategy.at("parameters")[0];
  for (const char* key : {"name", "description", "default", "min", "max", "unit"}) {
    EXPECT_TRUE(p0.contains(key)) << key;
  }
  const std::string pname = p0.at("name");
  const double value = (p0.at("min").get<double>() + p0.at("max").get<double>()) / 2.0;
  const json updated = s.put_strategy_config("corner", json{{"params", {{pname, value}}}});
  EXPECT_EQ(updated.at("config").at(pname), value);
  EXPECT_EQ(updated.at("config").size(), strategy.at("parameters").size()) << "defaults filled";
  auto put_config = [&](const json& b) { s.put_strategy_config("corner", b); };
  testing::expect_field_error(put_config, json{{"params", {{pname, p0.at("max").get<double>() + 1}}}},
                              "params." + pname, "out of range");
  testing::expect_field_error(put_config, json{{"params", {{"bogus", 1}}}}, "params.bogus",
                              "unknown parameter");
  try {
    s.strategy("nope");
    ADD_FAILURE() << "no error";
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 404);
  }
  EXPECT_EQ(s.strategies().at("strategies").size(), 3u);

  // A new Settings over the same store reads both back.
  service::Settings again(store_.get());
  EXPECT_EQ(again.objectives().at("objectives"), body.at("objectives"));
  EXPECT_EQ(again.strategy("corner").at("config").at(pname), value);

  // A match started without params uses the stored config, and the coach's objectives apply.
  const auto id = id_of(matches().start(json{{"strategy", "corner"}, {"opponent", "beginner"},
                                             {"best_of", 1}, {"seed", 4}}));
  matches().wait_idle();
  EXPECT_EQ(api::match_json(*store_, id).at("params").at(pname), value);
  bool saw_term = false;
  for (const auto& e : recorder_->events(id)) {
    if (e.at("type") != "strike_planned") continue;
    for (const auto& o : e.at("payload").at("objectives")) {
      saw_term = saw_term || (o.at("quantity") == "landing_speed" && o.at("weight") == 0.5);
    }
  }
  EXPECT_TRUE(saw_term);
}

TEST_F(ServiceTest, TrainingSessionRunsInTheBackgroundAndIsStored) {
  training_ = std::make_unique<service::TrainingService>(*store_, *settings_);
  std::ifstream in(std::string(PINGPONG_EXAMPLES_DIR) + "/drill_forehand_backhand.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const json drill = json::parse(ss.str());
  const json session = training_->start(json{{"drill", drill}, {"strategy", "corner"}, {"seed", 2}});
  EXPECT_EQ(session.at("status"), "running");
  const auto id = session.at("id").get<std::int64_t>();
  training_->wait_idle();
  const json done = training_->get(id);
  EXPECT_EQ(done.at("status"), "finished");
  EXPECT_EQ(done.at("fed").get<int>(), 10);
  EXPECT_EQ(done.at("balls").size(), 10u);
  auto start = [&](const json& r) { training_->start(r); };
  testing::expect_field_error(start, json{{"strategy", "corner"}}, "drill", "no drill");
  testing::expect_field_error(start, json{{"drill", drill}, {"strategy", "nope"}}, "strategy",
                              "unknown strategy");
  testing::expect_field_error(start, json{{"drill", drill}, {"strategy", "corner"}, {"seed", -2}},
                              "seed", "negative seed");
  try {
    training_->get(424242);
    ADD_FAILURE() << "no error";
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 404);
  }
}

}  // namespace
}  // namespace pingpong
