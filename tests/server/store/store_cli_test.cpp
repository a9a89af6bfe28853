// `pingpong match --db` and `pingpong train --db` as child processes, and a writer process
// killed with SIGKILL in the middle of a match: the file passes PRAGMA integrity_check, holds
// every finished rally whole (checked against a replay of the same seed in this process), and
// reopening marks the match aborted.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "server/api/event_api.hpp"
#include "server/api/json_util.hpp"
#include "server/api/opponent_api.hpp"
#include "server/api/replay_api.hpp"
#include "server/api/robot_api.hpp"
#include "server/store/store.hpp"
#include "strategies/registry.hpp"
#include "tests/server/store/store_json_view.hpp"
#include "tests/server/store/store_test_util.hpp"
#include "tests/support/cli_fixture.hpp"
#include "tests/support/pipe_child.hpp"

namespace {

using namespace pingpong;
using api::json;
using namespace store::testing;  // the *_json views
using store::testing::count_rows;
using store::testing::integrity;
using Cli = pingpong::testing::CliFixture;

TEST_F(Cli, MatchAndTrainWithDbWriteRowsThatCanBeQueried) {
  const auto db = (dir_ / "history.db").string();
  const auto m = run({"match", "--strategy", "corner", "--opponent", "beginner", "--best-of", "1",
                      "--seed", "3", "--preset", "paper", "--json", "--db", db});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const json summary = json::parse(m.out);
  const auto t = run({"train", "--drill", PINGPONG_EXAMPLES_DIR "/drill_forehand_backhand.json",
                      "--strategy", "random", "--seed", "5", "--preset", "paper", "--json",
                      "--db", db});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const json drill = json::parse(t.out);

  auto s = store::Store::open(db);
  const json list = list_matches_json(*s, {});
  ASSERT_EQ(list["matches"].size(), 1u);
  const json& match = list["matches"][0];
  EXPECT_EQ(match["id"], summary["match_id"]);
  EXPECT_EQ(match["status"], "finished");
  EXPECT_EQ(match["strategy"], "corner");
  EXPECT_EQ(match["opponent"], "beginner");
  EXPECT_EQ(match["seed"], 3);
  EXPECT_EQ(match["preset"], "paper");
  EXPECT_EQ(match["winner"], summary["winner"]);
  EXPECT_EQ(match["rallies"], summary["rallies"]);
  EXPECT_EQ(match["robot_strikes"], summary["robot_strikes"]);
  EXPECT_EQ(match["robot_returns_on_table"], summary["robot_returns_on_table"]);
  EXPECT_EQ(match["event_hash"], summary["event_hash"]);
  EXPECT_EQ(match["games"], summary["games"]);
  EXPECT_TRUE(match["params"].is_object());
  EXPECT_FALSE(match["params"].empty());  // the strategy's defaults, filled in
  const auto id = match["id"].get<std::int64_t>();
  EXPECT_EQ(get_match_json(*s, id, true)["rallies_detail"].size(),
            summary["rallies"].get<std::size_t>());

  const json sessions = list_training_sessions_json(*s, {});
  ASSERT_EQ(sessions["training_sessions"].size(), 1u);
  const auto sid = sessions["training_sessions"][0]["id"].get<std::int64_t>();
  EXPECT_EQ(sid, drill["session_id"]);
  const json session = get_training_session_json(*s, sid);
  EXPECT_EQ(session["status"], "finished");
  EXPECT_EQ(session["drill"]["name"], "forehand-backhand");
  EXPECT_EQ(session["fed"], drill["fed"]);
  EXPECT_EQ(session["returned"], drill["returned"]);
  EXPECT_EQ(session["balls"], drill["balls"]);
  const json stats = stats_json(*s);
  EXPECT_EQ(stats["by_strategy"][0]["key"], "corner");
  EXPECT_EQ(stats["by_strategy"][0]["matches"], 1);
  EXPECT_EQ(integrity(db), "ok");
}

// Collects the points of a match played in this process.
class PointCollector : public match::MatchObserver {
 public:
  void on_point(const match::PointEvent& p) override { points.push_back(api::encode_point(p)); }
  std::vector<json> points;
};

// Every envelope of a match's stored stream, in seq order, pages of 200 (Store::list_events).
json stored_stream(const store::Store& s, std::int64_t id) {
  json out = json::array();
  store::PageRequest page;
  page.page_size = 200;
  std::int64_t after = -1;
  for (;;) {
    const store::EventPage p = s.list_events(id, page);
    for (const auto& record : p.records) {
      for (auto& e : json::parse(record.envelopes)) {
        if (e["seq"].get<std::int64_t>() <= after) continue;  // a part shared with the last page
        if (e["seq"].get<std::int64_t>() > p.last_seq) break;
        after = e["seq"].get<std::int64_t>();
        e["stored_rally"] = record.rally ? json(*record.rally) : json(nullptr);
        out.push_back(std::move(e));
      }
    }
    if (!p.next_page_token) return out;
    page.page_token = *p.next_page_token;
  }
}

// `match --db` stores the match's event stream as the server stores its own (issue 18): a
// replay of a command-line match in the dashboard shows it. Checked against the same seed played
// in this process: every point, in order, with the same payload.
TEST_F(Cli, MatchWithDbStoresTheEventStreamTheServerWouldReplay) {
  const auto db = (dir_ / "events.db").string();
  const auto m = run({"match", "--strategy", "corner", "--opponent", "beginner", "--best-of", "1",
                      "--seed", "3", "--preset", "paper", "--json", "--db", db});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const json summary = json::parse(m.out);
  const auto id = summary["match_id"].get<std::int64_t>();

  auto s = store::Store::open(db);
  const json stream = stored_stream(*s, id);
  ASSERT_GE(stream.size(), 3u);
  for (std::size_t k = 0; k < stream.size(); ++k) {
    ASSERT_EQ(stream[k]["seq"], k) << "a gap in the stored stream";
    EXPECT_EQ(stream[k]["match"], id);
  }
  EXPECT_EQ(stream.front()["type"], "match_started");
  EXPECT_EQ(stream.front()["payload"]["id"], id);
  EXPECT_EQ(stream.front()["payload"]["status"], "running");
  EXPECT_EQ(stream.back()["type"], "match_over");
  EXPECT_EQ(stream.back()["payload"]["status"], "finished");
  EXPECT_EQ(stream.back()["payload"]["rallies"], summary["rallies"]);
  EXPECT_EQ(stream.back()["payload"]["winner"], summary["winner"]);
  EXPECT_TRUE(stream.front()["stored_rally"].is_null());
  EXPECT_TRUE(stream.back()["stored_rally"].is_null());

  // Each rally's envelopes are stored as that rally's part, from rally_started to its point.
  std::vector<json> points;
  int rally = -1;
  for (const auto& e : stream) {
    const std::string type = e["type"];
    if (type == "rally_started") {
      rally = e["payload"]["rally"].get<int>();
    }
    if (type != "match_started" && type != "match_over" && type != "game_over") {
      EXPECT_EQ(e["stored_rally"], rally) << type << " seq " << e["seq"];
    }
    if (type == "point") points.push_back(e["payload"]);
  }
  ASSERT_EQ(points.size(), summary["rallies"].get<std::size_t>());

  match::MatchConfig config;
  config.opponent = api::decode_opponent(json("beginner"), "opponent");
  config.rules.best_of = 1;
  config.planner = match::match_planner_options(planner::Preset::kPaper);
  config.seed = 3;
  config.robot = robot::wrist_robot();  // the CLI's default robot
  const auto strategy = strategies::Registry::global().create("corner", nlohmann::json::object());
  PointCollector replay;
  match::play_match(config, *strategy, &replay);
  ASSERT_EQ(replay.points.size(), points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    EXPECT_EQ(points[k], replay.points[k]) << "point " << k;
  }
}

// A write the store queues (a game's row) that fails makes `match --db` fail, naming the store's
// error, as it did before the recorder (which logs such failures for the server and keeps them
// for the command line). The failure is made by a trigger in the file.
TEST_F(Cli, MatchWithDbFailsWhenAQueuedWriteFails) {
  const auto db = (dir_ / "failing.db").string();
  {
    auto s = store::Store::open(db);  // created and migrated
  }
  {
    SQLite::Database raw(db, SQLite::OPEN_READWRITE);
    raw.exec("CREATE TRIGGER no_games BEFORE INSERT ON games BEGIN "
             "SELECT RAISE(ABORT, 'games refused by the test'); END");
  }
  const auto m = run({"match", "--strategy", "corner", "--opponent", "beginner", "--best-of", "1",
                      "--seed", "3", "--preset", "paper", "--json", "--db", db});
  EXPECT_NE(m.exit_code, 0) << m.out;
  EXPECT_NE(m.err.find("games refused by the test"), std::string::npos) << m.err;
  EXPECT_TRUE(m.out.empty()) << "no summary for a match whose rows were not written: " << m.out;
}

// The robot is stored with the match (the default: the wrist) and the session (a description
// FILE), and every strike's planned racket angles within the wrist's limits.
TEST_F(Cli, MatchAndTrainWithDbStoreTheRobotAndTheStrikesAngles) {
  const auto db = (dir_ / "robots.db").string();
  const auto m = run({"match", "--strategy", "corner", "--opponent", "beginner", "--best-of", "1",
                      "--seed", "5", "--preset", "paper", "--json", "--db", db});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const std::string robot_file = PINGPONG_EXAMPLES_DIR "/robot_slow_wrist.json";
  const auto t = run({"train", "--drill", PINGPONG_EXAMPLES_DIR "/drill_forehand_backhand.json",
                      "--strategy", "random", "--seed", "5", "--preset", "paper", "--json",
                      "--robot", robot_file, "--db", db});
  ASSERT_EQ(t.exit_code, 0) << t.err;

  auto s = store::Store::open(db);
  const json match = get_match_json(*s, json::parse(m.out)["match_id"].get<std::int64_t>(), true);
  EXPECT_EQ(match["robot"], api::encode_robot(api::named_robot("wrist")));
  const double limit = robot::wrist_robot().wrist.yaw.limit;
  int planned = 0, tilted = 0;
  for (const auto& rally : match["rallies_detail"]) {
    for (const auto& st : rally["strikes"]) {
      if (!st["feasible"].get<bool>()) continue;
      ++planned;
      const double yaw = st["racket_angles"][0].get<double>();
      const double pitch = st["racket_angles"][1].get<double>();
      EXPECT_LE(std::abs(yaw), limit + 1e-12);
      EXPECT_LE(std::abs(pitch), robot::wrist_robot().wrist.pitch.limit + 1e-12);
      if (yaw != 0.0 || pitch != 0.0) ++tilted;
    }
  }
  ASSERT_GT(planned, 0);
  EXPECT_GT(tilted, 0) << "the wrist never tilted the face";

  const json session =
      get_training_session_json(*s, json::parse(t.out)["session_id"].get<std::int64_t>());
  EXPECT_EQ(session["robot"]["name"], "slow wrist");
  EXPECT_EQ(session["robot"]["wrist"]["settle_time"], 0.03);
  EXPECT_EQ(session["robot"]["wrist"]["yaw"]["max_rate"], 6.0);
}

TEST_F(Cli, ANewerDatabaseIsRefusedWithExitStatusTwo) {
  const auto db = (dir_ / "newer.db").string();
  {
    SQLite::Database raw(db, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    raw.exec("PRAGMA user_version = 999");
  }
  const auto r = run({"match", "--strategy", "random", "--opponent", "beginner", "--best-of", "1",
                      "--db", db});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: db: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("schema version 999 is newer"), std::string::npos) << r.err;
}

// Stops the replay after `rallies` rallies and counts each rally's planned strikes.
class RallyCounter : public match::MatchObserver {
 public:
  explicit RallyCounter(int rallies) : rallies_(rallies) {}
  void before_rally(int rally, match::RallyControl& control) override {
    if (rally >= rallies_) control.stop = true;
  }
  void on_strike_planned(const planner::StrikePlan&, const match::ShotIntent& intent,
                         const match::StrikePlanInfo& info) override {
    strikes.resize(static_cast<std::size_t>(info.rally_index) + 1);
    strikes[static_cast<std::size_t>(info.rally_index)].push_back(intent.target);
  }
  void on_rally_started(int rally, match::Player) override {
    strikes.resize(static_cast<std::size_t>(rally) + 1);
  }
  std::vector<std::vector<planner::Vec2>> strikes;

 private:
  int rallies_;
};

TEST_F(Cli, AWriterKilledMidMatchLeavesEveryFinishedRallyWhole) {
  const auto db = (dir_ / "killed.db").string();
  const std::vector<std::string> args = {"match",   "--strategy", "spin-heavy", "--opponent",
                                         "advanced", "--best-of", "7",          "--seed",
                                         "17",      "--db",       db};
  std::vector<std::string> storage = {PINGPONG_BIN};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  // Poll the file until a few rallies are committed, then kill the writer.
  long long committed = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    try {
      committed = count_rows(db, "SELECT count(*) FROM rallies");
    } catch (const std::exception&) {
      continue;  // not created (or not migrated) yet
    }
    if (committed >= 4) break;
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the match ended before it was killed; status " << status;
  ASSERT_GE(committed, 4);

  EXPECT_EQ(integrity(db), "ok");
  const long long rallies = count_rows(db, "SELECT count(*) FROM rallies");
  ASSERT_GE(rallies, committed);
  EXPECT_EQ(count_rows(db, "SELECT status = 'running' FROM matches"), 1);
  EXPECT_EQ(count_rows(db, "SELECT rallies FROM matches"), rallies);  // totals in the same tx

  // Replay the same match in this process, up to the committed rallies: every rally in the file
  // has every strike the engine planned, with the same targets.
  match::MatchConfig config;
  config.opponent = api::decode_opponent(json("advanced"), "opponent");
  config.rules.best_of = 7;
  config.planner = match::match_planner_options(planner::Preset::kDefault);
  config.seed = 17;
  config.robot = robot::wrist_robot();  // the CLI's default robot
  const auto strategy =
      strategies::Registry::global().create("spin-heavy", nlohmann::json::object());
  RallyCounter replay(static_cast<int>(rallies));
  match::play_match(config, *strategy, &replay);
  ASSERT_GE(replay.strikes.size(), static_cast<std::size_t>(rallies));

  {
    auto s = store::Store::open(db);
    EXPECT_EQ(s->aborted_at_open(), 1);
    const json list = list_matches_json(*s, {});
    ASSERT_EQ(list["matches"].size(), 1u);
    const auto id = list["matches"][0]["id"].get<std::int64_t>();
    const json m = get_match_json(*s, id, true);
    EXPECT_EQ(m["status"], "aborted");
    ASSERT_EQ(m["rallies_detail"].size(), static_cast<std::size_t>(rallies));
    for (std::size_t r = 0; r < m["rallies_detail"].size(); ++r) {
      const json& got = m["rallies_detail"][r]["strikes"];
      const auto& want = replay.strikes[r];
      ASSERT_EQ(got.size(), want.size()) << "rally " << r;
      for (std::size_t k = 0; k < want.size(); ++k) {
        EXPECT_EQ(got[k]["target"], json::array({want[k].x(), want[k].y()})) << "rally " << r;
      }
    }
  }
  EXPECT_EQ(integrity(db), "ok");
}

// `train --drill -` reads the drill from standard input once: it used to read it a second time
// for the store's row and fail with "drill: invalid JSON … unexpected end of input". Through a
// pipe, as a controller would feed it; reads bounded so that a regression fails, not hangs.
TEST_F(Cli, TrainDrillFromStandardInputWithDbThroughAPipe) {
  constexpr std::chrono::seconds kBound{120};
  const auto db = (dir_ / "piped.db").string();
  const std::string drill =
      pingpong::testing::read_file(PINGPONG_EXAMPLES_DIR "/drill_forehand_backhand.json");
  pingpong::testing::PipeChild child({PINGPONG_BIN, "train", "--drill", "-", "--strategy", "random",
                            "--seed", "5", "--preset", "paper", "--json", "--db", db},
                           dir_ / "stderr.txt");
  ASSERT_TRUE(child.started());
  ASSERT_TRUE(child.write(drill));
  child.close_stdin();
  const auto out = child.read_to_end(kBound);
  ASSERT_TRUE(out.has_value()) << "no end of output";
  const int status = child.wait(kBound);
  ASSERT_EQ(status, 0) << pingpong::testing::read_file(dir_ / "stderr.txt");
  const json result = json::parse(*out);
  EXPECT_EQ(result["drill"], "forehand-backhand");

  // The same drill from a file: the same results, and the store keeps the drill as sent.
  const auto from_file = run({"train", "--drill", PINGPONG_EXAMPLES_DIR
                              "/drill_forehand_backhand.json", "--strategy", "random", "--seed",
                              "5", "--preset", "paper", "--json"});
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  json expected = json::parse(from_file.out);
  json got = result;
  got.erase("session_id");
  EXPECT_EQ(got, expected);
  auto s = store::Store::open(db);
  const json session = get_training_session_json(*s, result["session_id"].get<std::int64_t>());
  EXPECT_EQ(session["status"], "finished");
  EXPECT_EQ(session["drill"], json::parse(drill));
}

// `pingpong migrate-db FROM TO`: a whole history into an empty store, ids kept, every query
// answering alike (here SQLite into SQLite; postgres_store_test moves one into PostgreSQL); a
// missing FROM, a TO that already holds a history, and a missing argument are refused, naming
// which, and write nothing.
TEST_F(Cli, MigrateDbCopiesAWholeHistoryIntoAnEmptyStore) {
  const auto from = (dir_ / "from.db").string();
  const auto to = (dir_ / "to.db").string();
  ASSERT_EQ(run({"match", "--strategy", "corner", "--opponent", "beginner", "--best-of", "1",
                 "--seed", "3", "--preset", "paper", "--db", from})
                .exit_code,
            0);
  ASSERT_EQ(run({"train", "--drill", PINGPONG_EXAMPLES_DIR "/drill_forehand_backhand.json",
                 "--strategy", "random", "--seed", "5", "--preset", "paper", "--db", from})
                .exit_code,
            0);
  const auto moved = run({"migrate-db", from, to});
  ASSERT_EQ(moved.exit_code, 0) << moved.err;
  EXPECT_NE(moved.out.find("strikes "), std::string::npos) << moved.out;
  EXPECT_NE(moved.out.find("copied "), std::string::npos) << moved.out;
  {
    auto a = store::Store::open(from);
    auto b = store::Store::open(to);
    EXPECT_EQ(get_match_json(*b, 1, true), get_match_json(*a, 1, true));
    EXPECT_EQ(list_matches_json(*b, {}), list_matches_json(*a, {}));
    EXPECT_EQ(stats_json(*b), stats_json(*a));
    EXPECT_EQ(get_training_session_json(*b, 1), get_training_session_json(*a, 1));
    EXPECT_EQ(api::encode_event_page(b->list_events(1, {200, ""})),
              api::encode_event_page(a->list_events(1, {200, ""})));
    EXPECT_EQ(count_rows(to, "SELECT count(*) FROM strikes"),
              count_rows(from, "SELECT count(*) FROM strikes"));
    // The next match gets the next id.
    store::MatchInfo info;
    info.strategy = "random";
    info.opponent = "beginner";
    EXPECT_EQ(b->create_match(info), 2);
  }
  const auto again = run({"migrate-db", from, to});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("already holds a history"), std::string::npos) << again.err;
  const auto missing = run({"migrate-db", (dir_ / "none.db").string(), (dir_ / "x.db").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("FROM: no such file"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir_ / "none.db"));
  EXPECT_FALSE(fs::exists(dir_ / "x.db"));
  const auto one = run({"migrate-db", from});
  EXPECT_NE(one.exit_code, 0);
  EXPECT_NE(one.err.find("TO"), std::string::npos) << one.err;
}

}  // namespace
