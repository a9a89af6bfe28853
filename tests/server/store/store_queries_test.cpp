// The store's queries over synthetic matches (the test knows every row it writes): every list
// with its filters and pages, one match with its games, rallies and strikes, the aggregates
// against numbers computed here, the crash sweep, on both backends (store_backends.hpp); and the
// query strings' decoding.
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
#include "server/api/history_query.hpp"
#include "server/api/match_api.hpp"
#include "server/store/migrations.hpp"
#include "server/store/store.hpp"
#include "strategies/registry.hpp"
#include "tests/server/store/store_backends.hpp"
#include "tests/server/store/store_json_view.hpp"
#include "tests/server/store/store_test_clock.hpp"

namespace {

using namespace pingpong;
using api::json;
using store::Store;
using store::StoreError;
using store::testing::TestClock;
using namespace store::testing;  // the *_json views

struct SynthStrike {
  bool feasible = false, executed = false, landed = false, on_half = false;
  planner::Vec2 target = planner::Vec2::Zero(), landing = planner::Vec2::Zero();
  planner::Vec2 angles = planner::Vec2::Zero();  // the racket face's (ψ, θ)
  double error = 0.0;
};
struct SynthRally {
  std::vector<SynthStrike> strikes;
};
struct SynthMatch {
  std::int64_t id = 0;
  std::string strategy, opponent, status, started_at;
  match::Player winner = match::Player::kRobot;
  std::vector<SynthRally> rallies;
  int executed = 0, returns = 0;
};

// Drives a match writer with made-up events; returns what it wrote.
SynthMatch write_synthetic(Store& s, std::mt19937_64& rng, const std::string& strategy,
                           const std::string& opponent, const std::string& status) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SynthMatch m;
  m.strategy = strategy;
  m.opponent = opponent;
  m.status = status;
  store::MatchInfo info;
  info.strategy = strategy;
  info.params = {{"p", 1.5}};
  info.opponent = opponent;
  info.best_of = 3;
  info.seed = rng();
  m.id = s.create_match(info);
  auto w = s.match_writer(m.id);
  const int rallies = 1 + static_cast<int>(rng() % 6);
  int score_r = 0, score_o = 0;
  for (int r = 0; r < rallies; ++r) {
    SynthRally rally;
    w->on_rally_started(r, r % 2 == 0 ? match::Player::kRobot : match::Player::kOpponent);
    const int strikes = static_cast<int>(rng() % 4);
    for (int k = 0; k < strikes; ++k) {
      SynthStrike st;
      match::BallIncoming in;
      in.rally_index = r;
      in.strike_in_rally = k;
      in.observed.position = physics::Vec3(u(rng), -1.0, 0.1);
      in.truth.position = in.observed.position + physics::Vec3(0.001, 0, 0);
      in.lead_time = 0.4 + u(rng);
      w->on_ball_incoming(in);
      planner::StrikePlan plan;
      st.feasible = u(rng) < 0.8;
      plan.feasible = st.feasible;
      if (!st.feasible) plan.reason = "out of reach";
      const double vx = u(rng), vy = 2.0 + u(rng);
      st.angles = planner::Vec2(0.5 * u(rng) - 0.25, 0.1 * k);
      plan.strike =
          planner::make_strike(0.3, physics::Vec3(vx, vy, 1.0), st.angles.x(), st.angles.y());
      plan.outcome.landing = planner::Vec2(u(rng) - 0.5, 0.3 + u(rng));
      plan.outcome.cost = u(rng);
      match::ShotIntent intent;
      st.target = planner::Vec2(1.2 * u(rng) - 0.6, 0.2 + u(rng));
      intent.target = st.target;
      intent.objectives.push_back({planner::Quantity::kLandingSpeed, planner::Goal::kMax, 0.5});
      match::StrikePlanInfo pinfo;
      pinfo.rally_index = r;
      pinfo.strike_in_rally = k;
      pinfo.evaluations = 100 + k;
      pinfo.plan_time = 0.001 * (k + 1);
      w->on_strike_planned(plan, intent, pinfo);
      if (st.feasible) {
        match::StrikeExecuted e;
        e.rally_index = r;
        e.strike_in_rally = k;
        e.hit = u(rng) < 0.9;
        e.miss = e.hit ? world::Miss::kNone : world::Miss::kOffRacket;
        st.landed = e.hit && u(rng) < 0.8;
        e.landed = st.landed;
        st.landing = planner::Vec2(2.0 * u(rng) - 1.0, 1.7 * u(rng) - 0.2);
        e.landing = st.landing;
        st.on_half = st.landed && std::abs(st.landing.x()) <= 0.7625 && st.landing.y() > 0.0 &&
                     st.landing.y() <= 1.37;
        e.on_opponent_half = st.on_half;
        e.target = st.target;
        st.error = (st.landing - st.target).norm();
        st.executed = true;
        ++m.executed;
        if (st.on_half) ++m.returns;
        w->on_strike_executed(e);
      }
      rally.strikes.push_back(st);
    }
    match::PointEvent p;
    p.rally_index = r;
    p.winner = rng() % 2 ? match::Player::kRobot : match::Player::kOpponent;
    p.reason_text = "net";
    p.detail = "synthetic";
    (p.winner == match::Player::kRobot ? score_r : score_o) += 1;
    p.score = {score_r, score_o};
    w->on_point(p);
    m.rallies.push_back(rally);
  }
  m.winner = rng() % 2 ? match::Player::kRobot : match::Player::kOpponent;
  if (status == "finished" || status == "stopped") {
    match::GameOver g;
    g.game_index = 0;
    g.score = {score_r, score_o};
    w->on_game_over(g);
    match::MatchSummary sum;
    sum.winner = m.winner;
    sum.games = {{score_r, score_o}};
    sum.rallies = rallies;
    sum.robot_strikes = m.executed;
    sum.robot_returns_on_table = m.returns;
    sum.stopped = status == "stopped";
    sum.event_hash = rng();
    w->on_match_over(sum);
  } else if (status == "aborted") {
    s.mark_match(m.id, "aborted");
  }
  return m;
}

class SyntheticStoreTest : public store::testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (HasFatalFailure()) return;
    store_ = open(clock_.options());
    std::mt19937_64 rng(20261213);
    const char* strategies[] = {"random", "corner", "spin-heavy"};
    const char* opponents[] = {"beginner", "intermediate", "advanced"};
    const char* statuses[] = {"finished", "finished", "stopped", "aborted", "running"};
    for (int i = 0; i < 23; ++i) {
      // Some matches share a start time (the keyset's id tie-break must hold).
      if (i % 3 != 1) clock_.now += std::chrono::hours(7);
      SynthMatch m = write_synthetic(*store_, rng, strategies[rng() % 3], opponents[rng() % 3],
                                     statuses[rng() % 5]);
      m.started_at = store::format_time(clock_.now);
      matches_.push_back(m);
    }
    store_->flush();
  }

  // The matches this test wrote that pass `keep`, newest first (ids break ties).
  template <class Keep>
  std::vector<std::int64_t> expected(Keep keep) const {
    std::vector<const SynthMatch*> v;
    for (const auto& m : matches_) {
      if (keep(m)) v.push_back(&m);
    }
    std::sort(v.begin(), v.end(), [](const SynthMatch* a, const SynthMatch* b) {
      return a->started_at != b->started_at ? a->started_at > b->started_at : a->id > b->id;
    });
    std::vector<std::int64_t> ids;
    for (const auto* m : v) ids.push_back(m->id);
    return ids;
  }

  // Every page of a listing: the ids in the order returned; fails on a repeated id.
  std::vector<std::int64_t> page_all(store::MatchFilter f, int page_size) const {
    std::vector<std::int64_t> ids;
    std::set<std::int64_t> seen;
    f.page.page_size = page_size;
    for (int pages = 0; pages < 100; ++pages) {
      const json page = list_matches_json(*store_, f);
      EXPECT_LE(static_cast<int>(page["matches"].size()), page_size);
      for (const auto& m : page["matches"]) {
        const auto id = m["id"].get<std::int64_t>();
        EXPECT_TRUE(seen.insert(id).second) << "duplicate " << id;
        ids.push_back(id);
      }
      if (page["next_page_token"].is_null()) return ids;
      EXPECT_EQ(static_cast<int>(page["matches"].size()), page_size);
      f.page.page_token = page["next_page_token"].get<std::string>();
    }
    ADD_FAILURE() << "paging does not end";
    return ids;
  }

  TestClock clock_;
  std::unique_ptr<Store> store_;
  std::vector<SynthMatch> matches_;
};

TEST_P(SyntheticStoreTest, ListsEveryMatchNewestFirstOverEveryPageSize) {
  const auto all = expected([](const SynthMatch&) { return true; });
  ASSERT_EQ(all.size(), matches_.size());
  for (int size : {1, 2, 3, 5, 22, 23, 24, 200}) {
    EXPECT_EQ(page_all({}, size), all) << "page_size " << size;
  }
}

TEST_P(SyntheticStoreTest, FiltersByStrategyOpponentResultStatusAndDates) {
  for (const std::string s : {"random", "corner", "spin-heavy"}) {
    store::MatchFilter f;
    f.strategy = s;
    EXPECT_EQ(page_all(f, 4), expected([&](const SynthMatch& m) { return m.strategy == s; })) << s;
  }
  for (const std::string o : {"beginner", "intermediate", "advanced", "nobody"}) {
    store::MatchFilter f;
    f.opponent = o;
    EXPECT_EQ(page_all(f, 2), expected([&](const SynthMatch& m) { return m.opponent == o; })) << o;
  }
  for (const std::string st : {"running", "finished", "stopped", "aborted"}) {
    store::MatchFilter f;
    f.status = st;
    EXPECT_EQ(page_all(f, 3), expected([&](const SynthMatch& m) { return m.status == st; })) << st;
  }
  {
    store::MatchFilter f;
    f.result = "won";
    const auto won = expected([](const SynthMatch& m) {
      return m.status == "finished" && m.winner == match::Player::kRobot;
    });
    EXPECT_FALSE(won.empty());
    EXPECT_EQ(page_all(f, 3), won);
    f.result = "lost";
    EXPECT_EQ(page_all(f, 3), expected([](const SynthMatch& m) {
                return m.status == "finished" && m.winner == match::Player::kOpponent;
              }));
  }
  {
    // Strategy and result together, from the query-string decoder.
    const auto f = api::decode_match_filter({{"strategy", "corner"}, {"result", "lost"}});
    EXPECT_EQ(page_all(f, 2), expected([](const SynthMatch& m) {
                return m.strategy == "corner" && m.status == "finished" &&
                       m.winner == match::Player::kOpponent;
              }));
  }
  // A date range: the days of the 5th and 7th matches' starts, whole days.
  const std::string from_day = matches_[5].started_at.substr(0, 10);
  const std::string to_day = matches_[11].started_at.substr(0, 10);
  const auto f = api::decode_match_filter({{"from", from_day}, {"to", to_day}});
  const auto in_range = expected([&](const SynthMatch& m) {
    const std::string day = m.started_at.substr(0, 10);
    return day >= from_day && day <= to_day;
  });
  EXPECT_GT(in_range.size(), 2u);
  EXPECT_EQ(page_all(f, 2), in_range);
  // A time range, to the millisecond: from one match's start to another's, both included.
  const auto g =
      api::decode_match_filter({{"from", matches_[3].started_at}, {"to", matches_[9].started_at}});
  EXPECT_EQ(page_all(g, 3), expected([&](const SynthMatch& m) {
              return m.started_at >= matches_[3].started_at &&
                     m.started_at <= matches_[9].started_at;
            }));
}

TEST_P(SyntheticStoreTest, OneMatchWithItsGamesRalliesAndStrikes) {
  for (const auto& m : matches_) {
    const json got = get_match_json(*store_, m.id, true);
    EXPECT_EQ(got["id"], m.id);
    EXPECT_EQ(got["status"], m.status);
    EXPECT_EQ(got["strategy"], m.strategy);
    EXPECT_EQ(got["opponent"], m.opponent);
    EXPECT_EQ(got["params"], json({{"p", 1.5}}));
    EXPECT_EQ(got["started_at"], m.started_at);
    EXPECT_EQ(got["rallies"], static_cast<int>(m.rallies.size()));
    EXPECT_EQ(got["robot_strikes"], m.executed);
    EXPECT_EQ(got["robot_returns_on_table"], m.returns);
    EXPECT_EQ(got["finished_at"].is_null(), m.status == "running");
    if (m.status == "finished") {
      EXPECT_EQ(got["winner"], match::to_string(m.winner));
      EXPECT_EQ(got["games"].size(), 1u);
      EXPECT_EQ(got["games_detail"][0]["index"], 0);
      EXPECT_EQ(got["score"], json::array({0, 0}));
      EXPECT_TRUE(got["event_hash"].is_string());
    } else {
      EXPECT_TRUE(got["winner"].is_null());
    }
    ASSERT_EQ(got["rallies_detail"].size(), m.rallies.size());
    double error_sum = 0.0;
    int landed = 0;
    for (std::size_t r = 0; r < m.rallies.size(); ++r) {
      const json& rally = got["rallies_detail"][r];
      EXPECT_EQ(rally["index"], static_cast<int>(r));
      EXPECT_EQ(rally["server"], r % 2 == 0 ? "robot" : "opponent");
      EXPECT_EQ(rally["detail"], "synthetic");
      ASSERT_EQ(rally["strikes"].size(), m.rallies[r].strikes.size());
      for (std::size_t k = 0; k < m.rallies[r].strikes.size(); ++k) {
        const SynthStrike& want = m.rallies[r].strikes[k];
        const json& st = rally["strikes"][k];
        EXPECT_EQ(st["index"], static_cast<int>(k));
        EXPECT_EQ(st["feasible"], want.feasible);
        EXPECT_EQ(st["target"], json::array({want.target.x(), want.target.y()}));
        EXPECT_EQ(st["reason"].is_null(), want.feasible);
        EXPECT_EQ(st["objectives"][0]["quantity"], "landing_speed");
        EXPECT_EQ(st["evaluations"], 100 + static_cast<int>(k));
        EXPECT_EQ(st["racket_angles"], json::array({want.angles.x(), want.angles.y()}));
        EXPECT_TRUE(st["incoming"]["observed"]["position"].is_array());
        if (want.landed) {
          EXPECT_EQ(st["world_landing"], json::array({want.landing.x(), want.landing.y()}));
          EXPECT_DOUBLE_EQ(st["error"].get<double>(), want.error);
          error_sum += want.error;
          ++landed;
        } else {
          EXPECT_TRUE(st["world_landing"].is_null());
          EXPECT_TRUE(st["error"].is_null());
        }
        if (want.executed) {
          EXPECT_EQ(st["on_opponent_half"], want.on_half);
        }
        if (!want.feasible) {
          EXPECT_EQ(st["hit"], false);
        }
      }
    }
    if (landed == 0) {
      EXPECT_TRUE(got["mean_landing_error"].is_null());
    } else if (m.status == "running" || m.status == "aborted") {
      EXPECT_NEAR(got["mean_landing_error"].get<double>(), error_sum / landed, 1e-12);
    }
  }
  EXPECT_THROW(get_match_json(*store_, 999999), api::ApiError);
  try {
    get_match_json(*store_, 999999);
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 404);
  }
}

TEST_P(SyntheticStoreTest, RalliesPageOldestFirst) {
  for (const auto& m : matches_) {
    for (int size : {1, 2, 50}) {
      store::PageRequest page;
      page.page_size = size;
      std::vector<int> indices;
      for (int guard = 0; guard < 50; ++guard) {
        const json got = list_rallies_json(*store_, m.id, page);
        for (const auto& r : got["rallies"]) indices.push_back(r["index"].get<int>());
        if (got["next_page_token"].is_null()) break;
        page.page_token = got["next_page_token"].get<std::string>();
      }
      std::vector<int> want(m.rallies.size());
      for (std::size_t i = 0; i < want.size(); ++i) want[i] = static_cast<int>(i);
      EXPECT_EQ(indices, want) << "match " << m.id << " page_size " << size;
    }
  }
  try {
    list_rallies_json(*store_, 999999, {});
    FAIL();
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 404);
  }
}

TEST_P(SyntheticStoreTest, BadPagesAreFieldErrors) {
  const auto field_of = [](auto f) {
    try {
      f();
    } catch (const api::FieldError& e) {
      return e.field();
    }
    return std::string("<no error>");
  };
  store::MatchFilter f;
  f.page.page_token = "zz";
  EXPECT_EQ(field_of([&] { list_matches_json(*store_, f); }), "page_token");
  f.page.page_token = "6d7c";  // hex of "m|": too short
  EXPECT_EQ(field_of([&] { list_matches_json(*store_, f); }), "page_token");
  // A rallies token is not a matches token.
  store::PageRequest p;
  p.page_size = 1;
  const std::string rally_token =
      list_rallies_json(*store_, matches_[0].id, p)["next_page_token"].is_string()
          ? list_rallies_json(*store_, matches_[0].id, p)["next_page_token"].get<std::string>()
          : std::string("727c30");
  f.page.page_token = rally_token;
  EXPECT_EQ(field_of([&] { list_matches_json(*store_, f); }), "page_token");
  f.page.page_token.clear();
  f.page.page_size = 0;
  EXPECT_EQ(field_of([&] { list_matches_json(*store_, f); }), "page_size");
  p.page_size = 201;
  EXPECT_EQ(field_of([&] { list_training_sessions_json(*store_, p); }), "page_size");
  p.page_size = 10;
  p.page_token = "not hex!";
  EXPECT_EQ(field_of([&] { list_training_sessions_json(*store_, p); }), "page_token");
  EXPECT_EQ(field_of([&] { list_rallies_json(*store_, matches_[0].id, p); }), "page_token");
}

// The aggregates, against numbers computed here from the rows the test wrote.
TEST_P(SyntheticStoreTest, StatsPerStrategyAndPerOpponent) {
  const json stats = stats_json(*store_);
  for (const char* by : {"strategy", "opponent"}) {
    const json& list = stats[std::string("by_") + by];
    std::map<std::string, std::vector<const SynthMatch*>> groups;
    for (const auto& m : matches_) {
      groups[std::string(by) == "strategy" ? m.strategy : m.opponent].push_back(&m);
    }
    ASSERT_EQ(list.size(), groups.size());
    std::size_t i = 0;
    for (const auto& [key, ms] : groups) {
      const json& s = list[i++];
      ASSERT_EQ(s["key"], key);
      int finished = 0, wins = 0, strikes = 0, returns = 0;
      std::vector<double> errors;
      std::map<int, int> histogram;
      std::vector<std::vector<int>> heat(4, std::vector<int>(6, 0));
      for (const auto* m : ms) {
        if (m->status == "finished") {
          ++finished;
          if (m->winner == match::Player::kRobot) ++wins;
        }
        strikes += m->executed;
        returns += m->returns;
        for (const auto& r : m->rallies) {
          ++histogram[static_cast<int>(r.strikes.size())];
          for (const auto& st : r.strikes) {
            if (st.landed) errors.push_back(st.error);
            if (st.on_half) {
              const int col =
                  std::min(5, static_cast<int>((st.landing.x() + 0.7625) / (1.525 / 6)));
              const int row = std::min(3, static_cast<int>(st.landing.y() / (1.37 / 4)));
              ++heat[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)];
            }
          }
        }
      }
      EXPECT_EQ(s["matches"], static_cast<int>(ms.size())) << key;
      EXPECT_EQ(s["finished"], finished) << key;
      EXPECT_EQ(s["wins"], wins) << key;
      if (finished > 0) {
        EXPECT_DOUBLE_EQ(s["win_rate"].get<double>(), static_cast<double>(wins) / finished);
      } else {
        EXPECT_TRUE(s["win_rate"].is_null());
      }
      EXPECT_EQ(s["robot_strikes"], strikes) << key;
      EXPECT_EQ(s["returns_on_table"], returns) << key;
      if (strikes > 0) {
        EXPECT_DOUBLE_EQ(s["return_rate"].get<double>(), static_cast<double>(returns) / strikes);
      }
      ASSERT_FALSE(errors.empty()) << key;
      double sum = 0.0;
      for (double e : errors) sum += e;
      EXPECT_NEAR(s["mean_landing_error"].get<double>(), sum / static_cast<double>(errors.size()),
                  1e-12);
      std::sort(errors.begin(), errors.end());
      const std::size_t n = errors.size();
      const double median = n % 2 ? errors[n / 2] : (errors[n / 2 - 1] + errors[n / 2]) / 2;
      EXPECT_DOUBLE_EQ(s["median_landing_error"].get<double>(), median) << key;
      json hist = json::array();
      for (const auto& [len, count] : histogram)
        hist.push_back({{"strikes", len}, {"rallies", count}});
      EXPECT_EQ(s["rally_length_histogram"], hist) << key;
      EXPECT_EQ(s["landing_heatmap"]["columns"], 6);
      EXPECT_EQ(s["landing_heatmap"]["rows"], 4);
      EXPECT_EQ(s["landing_heatmap"]["counts"], json(heat)) << key;
    }
  }
  const json only = stats_json(*store_, store::StatsBy::kOpponent);
  EXPECT_FALSE(only.contains("by_strategy"));
  EXPECT_EQ(only["by_opponent"], stats["by_opponent"]);
}

TEST_P(SyntheticStoreTest, RunningMatchesAreAbortedAtReopen) {
  int running = 0;
  for (const auto& m : matches_) running += m.status == "running" ? 1 : 0;
  ASSERT_GT(running, 0);
  EXPECT_EQ(store_->count_matches("running"), running);
  store_.reset();
  store_ = open(clock_.options());
  EXPECT_EQ(store_->aborted_at_open(), running);
  EXPECT_EQ(store_->count_matches("running"), 0);
  for (const auto& m : matches_) {
    const std::string want = m.status == "running" ? "aborted" : m.status;
    EXPECT_EQ(store_->match_status(m.id), want);
    if (m.status == "running") {
      EXPECT_FALSE(get_match_json(*store_, m.id)["finished_at"].is_null());
    }
  }
}

PINGPONG_ON_EVERY_BACKEND(SyntheticStoreTest);

// ---- the other row types ----

TEST(StoreJson, DecodesQueryParametersNamingTheFieldAtFault) {
  const auto field_of = [](const api::QueryParams& q) {
    try {
      api::decode_match_filter(q);
    } catch (const api::FieldError& e) {
      return e.field() + ": " + e.reason();
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(field_of({{"page_size", "0"}}).substr(0, 20), "page_size: must be 1");
  EXPECT_EQ(field_of({{"page_size", "201"}}).substr(0, 9), "page_size");
  EXPECT_EQ(field_of({{"page_size", "12x"}}).substr(0, 9), "page_size");
  EXPECT_EQ(field_of({{"result", "draw"}}).substr(0, 6), "result");
  EXPECT_EQ(field_of({{"status", "paused"}}).substr(0, 6), "status");
  EXPECT_EQ(field_of({{"from", "2026-13-01"}}).substr(0, 4), "from");
  EXPECT_EQ(field_of({{"to", "yesterday"}}).substr(0, 2), "to");
  EXPECT_EQ(field_of({{"from", "2026-12-02"}, {"to", "2026-12-01"}}).substr(0, 2), "to");
  EXPECT_EQ(field_of({{"colour", "red"}}).substr(0, 6), "colour");
  EXPECT_EQ(field_of({{"strategy", "corner"}, {"page_size", "200"}}), "<no error>");
  const auto f = api::decode_match_filter({{"from", "2026-12-13"}, {"to", "2026-12-13T05:44Z"}});
  EXPECT_EQ(f.from, "2026-12-13T00:00:00.000Z");
  EXPECT_EQ(f.to, "2026-12-13T05:44:00.000Z");
  EXPECT_EQ(api::normalize_time("2026-12-13", "to", true), "2026-12-13T23:59:59.999Z");
  EXPECT_EQ(api::normalize_time("2026-12-13T05:44:53.1234+00:00", "x", false),
            "2026-12-13T05:44:53.123Z");
  EXPECT_EQ(api::decode_page({{"page_size", "7"}, {"page_token", "ab"}}).page_size, 7);
  EXPECT_THROW(api::decode_page({{"strategy", "x"}}), api::FieldError);
  EXPECT_EQ(api::decode_stats_by({}), store::StatsBy::kBoth);
  EXPECT_EQ(api::decode_stats_by({{"by", "opponent"}}), store::StatsBy::kOpponent);
  EXPECT_THROW(api::decode_stats_by({{"by", "colour"}}), api::FieldError);
  EXPECT_EQ(store::format_time(std::chrono::sys_days{std::chrono::year{2026} / 12 / 13} +
                               std::chrono::milliseconds(20693123)),
            "2026-12-13T05:44:53.123Z");
}

}  // namespace
