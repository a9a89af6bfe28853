// Attribution through the match service (issue 18): a realtime match whose strategy and
// objectives the coach changes mid-match (set_strategy, set_objectives, as the WebSocket's coach
// commands do): the stored rallies say what played each, as the strategy_changed /
// objectives_changed events announced, and /api/stats counts the rallies and strikes under the
// strategy that played them.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <random>

#include "server/api/history_api.hpp"
#include "server/api/history_query.hpp"
#include "server/service/match_service.hpp"
#include "server/service/settings.hpp"
#include "server/store/store.hpp"
#include "server/ws/hub.hpp"
#include "tests/server/ws/recorder.hpp"

namespace pingpong {
namespace {

using api::json;
using testing::Recorder;

class AttributionServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = std::filesystem::temp_directory_path() /
           ("pingpong_attribution_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(dir_);
    store_ = store::Store::open(dir_ / "test.db");
    settings_ = std::make_unique<service::Settings>(store_.get());
    recorder_ = std::make_shared<Recorder>();
    hub_.subscribe_all(recorder_);
    service::MatchServiceOptions o;
    o.workers = 1;
    o.time_scale = 0.05;  // realtime, sleeps scaled down
    matches_ = std::make_unique<service::MatchService>(*store_, *settings_, &hub_, o);
  }
  void TearDown() override {
    matches_.reset();
    settings_.reset();
    store_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // Waits until rally `index` has started (so every rally before it is stored) or the match is
  // over.
  bool wait_for_rally(std::int64_t id, int index) {
    return recorder_->wait_for(id, [index](const std::vector<json>& ev) {
      for (const auto& e : ev) {
        if (e.at("type") == "match_over") return true;
        if (e.at("type") == "rally_started" && e.at("payload").at("rally").get<int>() >= index) {
          return true;
        }
      }
      return false;
    });
  }

  std::filesystem::path dir_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<service::Settings> settings_;
  ws::Hub hub_;
  std::shared_ptr<Recorder> recorder_;
  std::unique_ptr<service::MatchService> matches_;
};

TEST_F(AttributionServiceTest, RalliesAfterAMidMatchSetStrategyAreAttributedToIt) {
  const json started = matches_->start(json{{"strategy", "corner"}, {"opponent", "beginner"},
                                            {"best_of", 5}, {"seed", 9}, {"pace", "realtime"}});
  const auto id = started.at("id").get<std::int64_t>();
  ASSERT_TRUE(wait_for_rally(id, 1));
  const json spin = json::array({{{"quantity", "spin"}, {"goal", "max"}, {"weight", 0.5}}});
  const int objectives_from = matches_->set_objectives(id, json{{"objectives", spin}});
  const int from = matches_->set_strategy(id, json{{"strategy", "spin-heavy"}});
  EXPECT_EQ(from, objectives_from);
  ASSERT_TRUE(wait_for_rally(id, from + 2));
  matches_->stop(id);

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

}  // namespace
}  // namespace pingpong
