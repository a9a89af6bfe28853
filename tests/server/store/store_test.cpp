// server/store on both backends (store_backends.hpp: a temporary SQLite file, a throw-away
// PostgreSQL's database): migrations (from empty and from every earlier version), a refused
// newer database, the settings' and training sessions' round trips, and a real short match
// written through the match writer. SQLite's own (SqliteStoreTest, on temporary files): a file
// that is not a database, one writer at a time, a URL is not a file; and, inside the tests of
// both, a SQLite file's integrity and WAL mode. The queries over synthetic matches are
// store_queries_test.cpp's.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "engine/match/drill.hpp"
#include "engine/match/match.hpp"
#include "server/api/drill_api.hpp"
#include "server/api/errors.hpp"
#include "server/api/match_api.hpp"
#include "server/store/migrations.hpp"
#include "server/store/store.hpp"
#include "strategies/registry.hpp"
#include "tests/server/store/store_backends.hpp"
#include "tests/server/store/store_json_view.hpp"
#include "tests/server/store/store_test_util.hpp"

namespace {

using namespace pingpong;
using api::json;
using store::Store;
using store::StoreError;
using store::testing::integrity;
using store::testing::TestClock;
using namespace store::testing;  // the *_json views

class StoreTest : public store::testing::BackendTest {
 protected:
  // The database's tables, from its dialect's catalogue.
  std::set<std::string> tables() const {
    auto db = connect();
    store::database::Statement q(
        *db, postgres() ? "SELECT table_name FROM information_schema.tables "
                          "WHERE table_schema = 'public' AND table_type = 'BASE TABLE'"
                        : "SELECT name FROM sqlite_schema WHERE type = 'table'");
    std::set<std::string> out;
    while (q.step()) out.insert(q.column(0).as_text());
    return out;
  }
  // Empties the database (no Store may have it open): a SQLite file is deleted, PostgreSQL's
  // schema dropped with everything in it and made again.
  void make_empty() const {
    if (postgres()) {
      exec("DROP SCHEMA public CASCADE; CREATE SCHEMA public");
      return;
    }
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(target() + suffix);
  }
};

// SQLite's own: a file's lock, a file that is not a database, a file's name that is not a URL.
using SqliteStoreTest = store::testing::TempDirTest;

// ---- migrations ----

TEST_P(StoreTest, MigratesAnEmptyFileToTheProgramsVersion) {
  ASSERT_EQ(Store::schema_version(), static_cast<int>(store::migrations().size()));
  ASSERT_EQ(store::postgres_migrations().size(), store::migrations().size());
  for (std::size_t i = 0; i < store::migrations().size(); ++i) {
    EXPECT_EQ(store::migrations()[i].version, static_cast<int>(i) + 1);
  }
  { auto s = open(); }
  EXPECT_EQ(version(), Store::schema_version());
  const auto t = tables();
  for (const char* name : {"matches", "games", "rallies", "strikes", "strategy_configs",
                           "objectives", "training_sessions", "training_balls"}) {
    EXPECT_TRUE(t.count(name)) << name;
  }
  if (!postgres()) {
    EXPECT_EQ(integrity(target()), "ok");
    SQLite::Database db(target(), SQLite::OPEN_READONLY);
    EXPECT_EQ(db.execAndGet("PRAGMA journal_mode").getString(), "wal");
  }
}

// Every earlier version: a database at version v (0 = an existing, empty database) is upgraded
// by applying the migrations after v (its dialect's), and keeps its rows.
TEST_P(StoreTest, UpgradesAFileFromEveryEarlierVersion) {
  const auto& all = postgres() ? store::postgres_migrations() : store::migrations();
  ASSERT_EQ(static_cast<int>(all.size()), Store::schema_version());
  for (int v = 0; v < Store::schema_version(); ++v) {
    make_empty();
    {
      auto db = connect();
      db->exec("CREATE TABLE keep_me (x INTEGER)");
      db->exec("INSERT INTO keep_me VALUES (42)");
      for (int i = 0; i < v; ++i) db->exec(all[static_cast<std::size_t>(i)].sql);
      set_version(*db, v);
    }
    ASSERT_EQ(version(), v);
    { auto s = open(); }
    EXPECT_EQ(version(), Store::schema_version()) << "from version " << v;
    EXPECT_EQ(count("SELECT x FROM keep_me"), 42);
    EXPECT_TRUE(tables().count("strikes"));
    if (!postgres()) {
      EXPECT_EQ(integrity(target()), "ok");
    }
  }
}

TEST_P(StoreTest, ReopeningAnUpToDateFileChangesNothing) {
  {
    auto s = open();
    put_objectives_json(*s, json::array());
  }
  {
    auto s = open();
    EXPECT_EQ(s->aborted_at_open(), 0);
  }
  EXPECT_EQ(version(), Store::schema_version());
  EXPECT_EQ(count("SELECT count(*) FROM objectives"), 1);
}

TEST_P(StoreTest, RefusesANewerDatabaseNamingBothVersions) {
  const int newer = Store::schema_version() + 7;
  {
    auto db = connect();
    set_version(*db, newer);
  }
  try {
    open();
    FAIL() << "a newer database was opened";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("schema version " + std::to_string(newer)), std::string::npos) << what;
    EXPECT_NE(what.find("this program's " + std::to_string(Store::schema_version())),
              std::string::npos)
        << what;
    EXPECT_NE(what.find(target()), std::string::npos) << what;
  }
  EXPECT_EQ(version(), newer);  // untouched
  EXPECT_FALSE(tables().count("matches"));
}

TEST_F(SqliteStoreTest, RefusesAFileThatIsNotADatabaseAndAMissingFolder) {
  const auto junk = db_path("junk.db");
  std::ofstream(junk) << "this is not an SQLite database, it is a text file of some length....";
  EXPECT_THROW(Store::open(junk), StoreError);
  EXPECT_THROW(Store::open(dir_ / "no" / "such" / "folder" / "x.db"), StoreError);
}

// --db takes a postgresql:// URL (issue 20); a program built without the PostgreSQL backend
// (-DPINGPONG_POSTGRES=OFF, the default until scripts/setup.sh installs libpqxx) says so.
TEST_F(SqliteStoreTest, AUrlOpensThePostgresBackendOrSaysItIsNotBuiltIn) {
  EXPECT_TRUE(Store::is_url("postgresql://coach@db.example/pingpong"));
  EXPECT_FALSE(Store::is_url(db_path().string()));
  // Nothing listens on port 1: a build with the backend says it cannot connect (postgres_store_test
  // opens a real one), a build without it says so; neither hangs or opens a file of that name.
  try {
    Store::open_target("postgresql://coach@127.0.0.1:1/pingpong");
    FAIL() << "a URL to nowhere opened";
  } catch (const StoreError& e) {
#ifdef PINGPONG_HAVE_POSTGRES
    EXPECT_NE(std::string(e.what()).find("cannot connect"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("127.0.0.1"), std::string::npos) << e.what();
#else
    EXPECT_NE(std::string(e.what()).find("without PostgreSQL"), std::string::npos) << e.what();
#endif
  }
}

TEST_F(SqliteStoreTest, OneWriterAtATimeSoALiveMatchIsNeverMarkedAborted) {
  auto first = Store::open(db_path());
  store::MatchInfo info;
  info.strategy = "random";
  info.opponent = "beginner";
  const std::int64_t live = first->create_match(info);
  // A second writer (another process, or here another open) is refused while the first lives,
  // and its refusal says why and who holds the file; the live match stays running.
  try {
    Store::open(db_path());
    FAIL() << "a second writer opened the file";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("in use by another pingpong process"), std::string::npos) << what;
    EXPECT_NE(what.find("pid " + std::to_string(::getpid())), std::string::npos) << what;
  }
  EXPECT_EQ(first->match_status(live), "running");
  first.reset();
  // Once the first is closed the file opens again, and (as after a crash) the match it left
  // running is aborted.
  auto second = Store::open(db_path());
  EXPECT_EQ(second->aborted_at_open(), 1);
  EXPECT_EQ(second->match_status(live), "aborted");
}

// ---- synthetic matches: the test knows every row it writes ----
TEST_P(StoreTest, StrategyConfigsAreVersionedAndTheLatestWins) {
  TestClock clock;
  auto s = open(clock.options());
  EXPECT_FALSE(s->strategy_config("corner").has_value());
  s->put_strategy_config("corner", {{"margin", 0.1}});
  s->put_strategy_config("random", {{"spread", 0.3}});
  s->put_strategy_config("corner", {{"margin", 0.2}});
  EXPECT_EQ(*s->strategy_config("corner"), json({{"margin", 0.2}}));
  const auto all = s->strategy_configs();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all.at("corner"), json({{"margin", 0.2}}));
  EXPECT_EQ(all.at("random"), json({{"spread", 0.3}}));
  EXPECT_EQ(count("SELECT count(*) FROM strategy_configs"), 3);
}

TEST_P(StoreTest, ObjectivesAreVersionedWithTheirTime) {
  TestClock clock;
  auto s = open(clock.options());
  EXPECT_EQ(objectives_json(*s), json({{"objectives", json::array()}, {"updated_at", nullptr}}));
  const json first = json::array({{{"quantity", "spin"}, {"goal", "max"}, {"weight", 0.25}}});
  const json second = json::array({{{"quantity", "max_height"}, {"goal", "min"}, {"weight", 1.0}},
                                   {{"quantity", "landing_vy"}, {"goal", "max"}, {"weight", 2.0}}});
  put_objectives_json(*s, first);
  clock.now += std::chrono::minutes(3);
  const json put = put_objectives_json(*s, second);
  EXPECT_EQ(put["objectives"], second);
  EXPECT_EQ(put["updated_at"], store::format_time(clock.now));
  EXPECT_EQ(objectives_json(*s), put);
}

match::DrillConfig fast_drill(const match::Drill& drill) {
  match::DrillConfig config;
  config.drill = drill;
  config.robot.planner = match::match_planner_options(planner::Preset::kPaper);
  config.seed = 4;
  return config;
}

// A hit that goes into the net and never comes down has no landing and no error, in the store
// as in `pingpong train --json` (schema 0006: `landed`); one that came down keeps both.
TEST_P(StoreTest, ABallHitIntoTheNetHasNoLanding) {
  auto s = open();
  const json drill_json = {
      {"name", "net"},
      {"balls", json::array({{{"placement", {0.3, -0.9}}, {"speed", 5.5}, {"repeat", 2}}})}};
  const match::Drill drill = api::decode_drill(drill_json);
  const auto strategy = strategies::Registry::global().create("corner", nlohmann::json::object());
  match::DrillResult result = match::run_drill(fast_drill(drill), *strategy);
  ASSERT_EQ(result.records.size(), 2u);
  match::DrillRecord& net = result.records[0];
  net.hit = true;
  net.landed = false;
  net.landing = match::Vec2::Zero();
  net.error = 0.0;
  match::DrillRecord& down = result.records[1];
  down.hit = true;
  down.landed = true;
  down.landing = match::Vec2(0.4, 0.9);
  down.error = 0.05;
  store::TrainingInfo info;
  info.drill = drill_json;
  info.drill_name = drill.name;
  info.strategy = "corner";
  const auto id = s->create_training_session(info);
  s->finish_training_session(id, result);
  s->flush();
  const auto balls = s->training_balls(id);
  ASSERT_EQ(balls.size(), 2u);
  EXPECT_TRUE(balls[0].hit);
  EXPECT_FALSE(balls[0].landing.has_value());
  EXPECT_FALSE(balls[0].error.has_value());
  ASSERT_TRUE(balls[1].landing.has_value());
  EXPECT_EQ((*balls[1].landing)[0], 0.4);
  EXPECT_EQ((*balls[1].landing)[1], 0.9);
  EXPECT_EQ(balls[1].error, 0.05);
  const json cli = api::encode_drill_result(drill, result);
  EXPECT_FALSE(cli["balls"][0].contains("landing"));
  EXPECT_FALSE(cli["balls"][0].contains("error"));
  EXPECT_EQ(get_training_session_json(*s, id)["balls"], cli["balls"]);
}

// A file from before schema/NNNN_ball_landed.sql: its balls have landed NULL and read as they
// did (a hit is a landing, with its error; a ball not hit has neither), and a ball stored after
// the upgrade keeps what it says.
TEST_P(StoreTest, BallsStoredBeforeTheLandedColumnReadAsBefore) {
  const std::string columns =
      "INSERT INTO training_balls (session_id, idx, ball, repetition, time, fed, aim_x, aim_y, "
      "aim_speed, aim_spin, feasible, hit, returned, target_x, target_y, landing_x, landing_y, "
      "error, evaluations) VALUES ";
  make_before(
      "_ball_landed.sql",
      "INSERT INTO training_sessions (id, status, drill, drill_name, strategy, seed, "
      "started_at, fed, returned) VALUES (1, 'finished', "
      "'{\"name\":\"old\",\"balls\":[{\"placement\":[0.3,-0.9],\"speed\":5.5,\"repeat\":2}]}', "
      "'old', 'corner', 3, '2026-12-10T09:00:00.000Z', 2, 1);" +
          columns +
          "(1, 0, 0, 0, 0.0, 1, 0.3, -0.9, 5.5, '[0,0,0]', 1, 1, 1, 0.4, 0.9, 0.41, 0.88, "
          "0.0224, 1200);" +
          columns +
          "(1, 1, 0, 1, 2.0, 1, 0.3, -0.9, 5.5, '[0,0,0]', 0, 0, 0, 0.4, 0.9, 0, 0, 0, 1200)");
  if (HasFatalFailure()) return;
  auto s = open();
  EXPECT_EQ(version(), Store::schema_version());
  EXPECT_EQ(count("SELECT count(*) FROM training_balls WHERE landed IS NULL"), 2);
  const auto balls = s->training_balls(1);
  ASSERT_EQ(balls.size(), 2u);
  EXPECT_TRUE(balls[0].hit);
  ASSERT_TRUE(balls[0].landing.has_value());
  EXPECT_EQ((*balls[0].landing)[0], 0.41);
  EXPECT_EQ((*balls[0].landing)[1], 0.88);
  EXPECT_EQ(balls[0].error, 0.0224);
  EXPECT_FALSE(balls[1].hit);
  EXPECT_FALSE(balls[1].landing.has_value());
  EXPECT_FALSE(balls[1].error.has_value());
  const json session = get_training_session_json(*s, 1);
  EXPECT_EQ(session["balls"][0]["landing"], json::array({0.41, 0.88}));
  EXPECT_EQ(session["balls"][0]["error"], 0.0224);
  EXPECT_FALSE(session["balls"][1].contains("landing"));
}

TEST_P(StoreTest, TrainingSessionsRoundTripWithTheirBalls) {
  TestClock clock;
  auto s = open(clock.options());
  const json drill_json = {
      {"name", "two"},
      {"balls",
       json::array(
           {{{"placement", {0.3, -0.9}}, {"speed", 5.5}, {"repeat", 3}},
            {{"placement", {-0.3, -0.8}}, {"speed", 5.0}, {"spin", "backspin"}, {"repeat", 2}}})}};
  const match::Drill drill = api::decode_drill(drill_json);
  const auto strategy = strategies::Registry::global().create("corner", nlohmann::json::object());
  const match::DrillResult result = match::run_drill(fast_drill(drill), *strategy);
  ASSERT_EQ(result.records.size(), 5u);

  store::TrainingInfo info;
  info.drill = drill_json;
  info.drill_name = drill.name;
  info.strategy = "corner";
  info.params = {{"margin", 0.1}};
  info.seed = 4;
  info.preset = "paper";
  const auto id = s->create_training_session(info);
  json running = get_training_session_json(*s, id);
  EXPECT_EQ(running["status"], "running");
  EXPECT_TRUE(running["fed"].is_null());
  EXPECT_EQ(running["balls"], json::array());

  clock.now += std::chrono::seconds(30);
  s->finish_training_session(id, result);
  s->flush();
  const json got = get_training_session_json(*s, id);
  const json want = api::encode_drill_result(drill, result);
  EXPECT_EQ(got["id"], id);
  EXPECT_EQ(got["status"], "finished");
  EXPECT_EQ(got["drill"], drill_json);
  EXPECT_EQ(got["strategy"], "corner");
  EXPECT_EQ(got["params"], info.params);
  EXPECT_EQ(got["seed"], 4);
  EXPECT_EQ(got["finished_at"], store::format_time(clock.now));
  EXPECT_EQ(got["fed"], want["fed"]);
  EXPECT_EQ(got["returned"], want["returned"]);
  EXPECT_EQ(got["return_rate"], want["return_rate"]);
  EXPECT_EQ(got["mean_error"], want["mean_error"]);
  EXPECT_EQ(got["median_error"], want["median_error"]);
  EXPECT_EQ(got["p90_error"], want["p90_error"]);
  EXPECT_EQ(got["landing_map"], want["landing_map"]["counts"]);
  EXPECT_EQ(got["balls"], want["balls"]);  // bit for bit: the doubles round-trip exactly

  // A second session, aborted; the list is newest first, without balls, paged.
  clock.now += std::chrono::seconds(30);
  const auto id2 = s->create_training_session(info);
  s->mark_training_session(id2, "aborted");
  s->flush();
  store::PageRequest page;
  page.page_size = 1;
  const json p1 = list_training_sessions_json(*s, page);
  ASSERT_EQ(p1["training_sessions"].size(), 1u);
  EXPECT_EQ(p1["training_sessions"][0]["id"], id2);
  EXPECT_EQ(p1["training_sessions"][0]["status"], "aborted");
  EXPECT_FALSE(p1["training_sessions"][0].contains("balls"));
  page.page_token = p1["next_page_token"].get<std::string>();
  const json p2 = list_training_sessions_json(*s, page);
  ASSERT_EQ(p2["training_sessions"].size(), 1u);
  EXPECT_EQ(p2["training_sessions"][0]["id"], id);
  EXPECT_TRUE(p2["next_page_token"].is_null());
  EXPECT_THROW(get_training_session_json(*s, id2 + 100), api::ApiError);
}

TEST_P(StoreTest, RunningTrainingSessionsAreAbortedAtReopen) {
  {
    auto s = open();
    store::TrainingInfo info;
    info.drill_name = "d";
    info.strategy = "random";
    s->create_training_session(info);
  }
  auto s = open();
  EXPECT_EQ(s->aborted_at_open(), 1);
  EXPECT_EQ(list_training_sessions_json(*s, {})["training_sessions"][0]["status"], "aborted");
}

// ---- a real match through the match writer ----

// Counts what the engine reported.
class Counter : public match::MatchObserver {
 public:
  void on_strike_planned(const planner::StrikePlan&, const match::ShotIntent& intent,
                         const match::StrikePlanInfo& info) override {
    planned.push_back({info.rally_index, intent.target});
  }
  void on_strike_executed(const match::StrikeExecuted&) override { ++executed; }
  void on_point(const match::PointEvent&) override { ++points; }
  std::vector<std::pair<int, planner::Vec2>> planned;
  int executed = 0, points = 0;
};

class Both : public match::MatchObserver {
 public:
  Both(match::MatchObserver* a, match::MatchObserver* b) : a_(a), b_(b) {}
  void on_rally_started(int r, match::Player p) override {
    a_->on_rally_started(r, p);
    b_->on_rally_started(r, p);
  }
  void on_ball_incoming(const match::BallIncoming& x) override {
    a_->on_ball_incoming(x);
    b_->on_ball_incoming(x);
  }
  void on_strike_planned(const planner::StrikePlan& p, const match::ShotIntent& i,
                         const match::StrikePlanInfo& f) override {
    a_->on_strike_planned(p, i, f);
    b_->on_strike_planned(p, i, f);
  }
  void on_strike_executed(const match::StrikeExecuted& x) override {
    a_->on_strike_executed(x);
    b_->on_strike_executed(x);
  }
  void on_point(const match::PointEvent& x) override {
    a_->on_point(x);
    b_->on_point(x);
  }
  void on_game_over(const match::GameOver& x) override {
    a_->on_game_over(x);
    b_->on_game_over(x);
  }
  void on_match_over(const match::MatchSummary& x) override {
    a_->on_match_over(x);
    b_->on_match_over(x);
  }

 private:
  match::MatchObserver* a_;
  match::MatchObserver* b_;
};

// on_point returns once the rally is committed (the server announces the point after it), and a
// rally that cannot be written is an error there, naming the match and the rally, not a line on
// standard error while the match goes on. Here the match row does not exist (a foreign key).
TEST_P(StoreTest, ARallyIsCommittedWhenOnPointReturnsAndAFailedOneThrows) {
  auto s = open();
  store::MatchInfo info;
  info.strategy = "corner";
  info.opponent = "beginner";
  const auto id = s->create_match(info);
  match::PointEvent p;
  p.winner = match::Player::kRobot;
  p.reason_text = "net";
  p.score = {1, 0};
  auto w = s->match_writer(id);
  w->on_rally_started(0, match::Player::kRobot);
  w->on_point(p);
  {
    // No flush: another connection sees the rally at once.
    auto check = connect();
    store::database::Statement q(*check, "SELECT COUNT(*) FROM rallies WHERE match_id = ?");
    q.bind(1, static_cast<std::int64_t>(id));
    ASSERT_TRUE(q.step());
    EXPECT_EQ(q.column(0).as_int(), 1);
  }
  auto orphan = s->match_writer(id + 1000);
  orphan->on_rally_started(4, match::Player::kOpponent);
  try {
    orphan->on_point(p);
    ADD_FAILURE() << "a rally of a match that does not exist was written";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("match " + std::to_string(id + 1000) + " rally 4: a write failed"),
              std::string::npos)
        << what;
  }
  EXPECT_NO_THROW(s->flush());  // the failure was the caller's to handle, not a queued error
}

TEST_P(StoreTest, ARealMatchWrittenThroughTheMatchWriterReadsBack) {
  auto s = open();
  match::MatchConfig config;
  config.rules.best_of = 1;
  config.opponent = match::beginner();
  config.planner = match::match_planner_options(planner::Preset::kPaper);
  config.seed = 11;
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  store::MatchInfo info;
  info.strategy = "random";
  info.opponent = config.opponent.name;
  info.best_of = 1;
  info.seed = 11;
  info.preset = "paper";
  const auto id = s->create_match(info);
  EXPECT_EQ(s->match_status(id), "running");
  auto writer = s->match_writer(id);
  Counter counter;
  Both both(writer.get(), &counter);
  const match::MatchSummary summary = match::play_match(config, *strategy, &both);
  s->flush();

  const json m = get_match_json(*s, id, true);
  EXPECT_EQ(m["status"], "finished");
  EXPECT_EQ(m["winner"], match::to_string(summary.winner));
  EXPECT_EQ(m["rallies"], summary.rallies);
  EXPECT_EQ(m["rallies_detail"].size(), static_cast<std::size_t>(summary.rallies));
  EXPECT_EQ(counter.points, summary.rallies);
  EXPECT_EQ(m["robot_strikes"], summary.robot_strikes);
  EXPECT_EQ(counter.executed, summary.robot_strikes);
  EXPECT_EQ(m["robot_returns_on_table"], summary.robot_returns_on_table);
  EXPECT_NEAR(m["mean_landing_error"].get<double>(), summary.mean_landing_error, 1e-15);
  EXPECT_EQ(m["event_hash"], api::hash_hex(summary.event_hash));
  ASSERT_EQ(m["games"].size(), summary.games.size());
  EXPECT_EQ(m["games"][0], json::array({summary.games[0].first, summary.games[0].second}));
  std::size_t strikes = 0;
  double error_sum = 0.0;
  int landed = 0, executed = 0;
  for (const auto& rally : m["rallies_detail"]) {
    for (const auto& st : rally["strikes"]) {
      const auto& [rally_index, target] = counter.planned[strikes];
      EXPECT_EQ(rally["index"], rally_index);
      EXPECT_EQ(st["target"], json::array({target.x(), target.y()}));
      if (!st["error"].is_null()) {
        error_sum += st["error"].get<double>();
        ++landed;
      }
      if (!st["serve"].get<bool>() && !st["hit"].is_null() && st["feasible"].get<bool>())
        ++executed;
      ++strikes;
    }
  }
  EXPECT_EQ(strikes, counter.planned.size());
  EXPECT_EQ(executed, summary.robot_strikes);
  ASSERT_GT(landed, 0);
  EXPECT_NEAR(error_sum / landed, summary.mean_landing_error, 1e-12);
  // The rally list pages through the same rallies.
  EXPECT_EQ(list_rallies_json(*s, id, {})["rallies"], m["rallies_detail"]);
  if (!postgres()) {
    EXPECT_EQ(integrity(target()), "ok");
  }
}

PINGPONG_ON_EVERY_BACKEND(StoreTest);

}  // namespace
