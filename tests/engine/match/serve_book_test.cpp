// The robot's serve book (engine/match/serve_book.hpp): its cells tile the opponent's half, a
// cell's serve does not depend on what was asked before it nor on who asks, a serve from it
// lands where the full search's would at a fraction of the evaluations, and matches that share
// a book (also from two threads at once) play exactly as matches with books of their own, a
// match refuses a book made for another configuration, and a planner without a refinement serves
// without it.
#include "engine/match/serve_book.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/match/match.hpp"
#include "engine/robot/robot.hpp"
#include "strategies/registry.hpp"
#include "tests/engine/match/wrist_config.hpp"

namespace {

using namespace pingpong;
using match::ServeBook;
using planner::Vec2;

using pingpong::testing::wrist_config;

// Targets spread over the opponent's half, a few to a cell.
std::vector<Vec2> targets() {
  std::vector<Vec2> out;
  for (double x : {-0.55, -0.2, 0.05, 0.35, 0.6}) {
    for (double y : {0.3, 0.75, 1.15}) out.emplace_back(x, y);
  }
  return out;
}

TEST(ServeBook, RejectsACellOutsideItsRange) {
  const match::MatchConfig config = wrist_config(1);
  const planner::StrikeModel model = match::planning_model(config);
  for (double cell : {0.0, -0.2, 0.005, 1.5, std::numeric_limits<double>::quiet_NaN(),
                      std::numeric_limits<double>::infinity()}) {
    try {
      ServeBook book(model, config.planner, cell);
      ADD_FAILURE() << "accepted cell " << cell;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("cell"), std::string::npos) << e.what();
    }
  }
}

TEST(ServeBook, ItsCellsTileTheOpponentsHalfWithCentresOnIt) {
  const match::MatchConfig config = wrist_config(1);
  const planner::StrikeModel model = match::planning_model(config);
  const physics::TableParams table;
  for (double size : {0.2, 0.15, 0.5, 1.0}) {
    ServeBook book(model, config.planner, size);
    for (double x = -table.half_width(); x <= table.half_width(); x += 0.05) {
      for (double y = 0.0; y <= table.half_length(); y += 0.05) {
        const auto cell = book.cell_of(Vec2(x, y));
        const Vec2 centre = book.centre_of(cell);
        EXPECT_TRUE(table.on_opponent_half(centre.x(), centre.y())) << size << " " << x << " " << y;
        EXPECT_EQ(book.cell_of(centre), cell);
        // No farther from its centre than a cell's half diagonal.
        EXPECT_LE((centre - Vec2(x, y)).norm(), size / std::sqrt(2.0) + 1e-12);
      }
    }
  }
}

TEST(ServeBook, ACellsServeDependsOnlyOnTheCellAndTheObjectives) {
  const match::MatchConfig config = wrist_config(1);
  ServeBook forward(match::planning_model(config), config.planner);
  ServeBook backward(match::planning_model(config), config.planner);
  const std::vector<Vec2> ts = targets();
  // `forward` is asked first by the targets in order, `backward` first by the cells' centres in
  // reverse: an entry that depended on the first asker's target or on the order would differ.
  std::vector<std::optional<planner::StrikeVector>> a, b(ts.size());
  for (const Vec2& t : ts) a.push_back(forward.serve_for(t, {}));
  for (std::size_t k = ts.size(); k-- > 0;) {
    const Vec2 centre = backward.centre_of(backward.cell_of(ts[k]));
    ASSERT_GT((centre - ts[k]).norm(), 0.01) << k;  // another target of the same cell
    b[k] = backward.serve_for(centre, {});
  }
  int feasible = 0;
  for (std::size_t k = 0; k < ts.size(); ++k) {
    ASSERT_EQ(a[k].has_value(), b[k].has_value()) << k;
    if (!a[k]) continue;
    ++feasible;
    EXPECT_EQ(*a[k], *b[k]) << k;  // bit for bit
    // Two targets of one cell get that cell's serve.
    EXPECT_EQ(*backward.serve_for(ts[k], {}), *a[k]) << k;
  }
  EXPECT_GE(feasible, 12);
  EXPECT_EQ(forward.size(), backward.size());
  EXPECT_EQ(forward.size(), ts.size());  // 15 targets in 15 different cells
  // Objectives are a key of their own: the same cell with a term is planned apart.
  const std::vector<planner::Objective> fast{
      {planner::Quantity::kLandingSpeed, planner::Goal::kMax, 1.0}};
  const auto with_term = forward.serve_for(ts[4], fast);
  EXPECT_EQ(forward.size(), ts.size() + 1);
  ASSERT_TRUE(with_term && a[4]);
  EXPECT_NE(*with_term, *a[4]);
  // A NaN or far-off target still names a cell (the grid's edge), and no serve.
  EXPECT_EQ(forward.cell_of(Vec2(std::nan(""), 1e300)), std::make_pair(0, 6));
  EXPECT_EQ(forward.cell_of(Vec2(-1e300, -1e300)), std::make_pair(0, 0));
  EXPECT_FALSE(forward.serve_for(Vec2(std::nan(""), 0.5), {}));
  // Off the opponent's half: no serve, nothing planned.
  EXPECT_FALSE(forward.serve_for(Vec2(0.0, -0.5), {}));
  EXPECT_FALSE(forward.serve_for(Vec2(0.9, 0.5), {}));
  EXPECT_EQ(forward.size(), ts.size() + 1);
}

TEST(ServeBook, AServeFromTheBookLandsOnItsTargetForAFractionOfTheSearch) {
  const match::MatchConfig config = wrist_config(1);
  const planner::StrikeModel model = match::planning_model(config);
  ServeBook book(model, config.planner);
  int local = 0, compared = 0;
  std::uint64_t seed = 11;
  for (const Vec2& target : targets()) {
    const auto warm = book.serve_for(target, {});
    if (!warm) continue;
    planner::PlanRequest request;
    request.ball = match::robot_toss(target, model.flight.g);
    request.ball.position += physics::Vec3(0.002, -0.001, 0.001);  // the robot's reading of it
    request.target = target;
    request.options = config.planner;
    request.options.serve = true;
    request.options.seed = ++seed;
    planner::RobotStart start;
    start.racket.position = model.robot.ready;
    request.robot = start;
    const planner::StrikePlan full = planner::plan_strike(model, request);
    request.warm_start = *warm;
    request.options.local_first = true;
    const planner::StrikePlan from_book = planner::plan_strike(model, request);
    ASSERT_TRUE(full.feasible);
    ASSERT_TRUE(from_book.feasible) << from_book.reason;
    ++compared;
    EXPECT_LE(from_book.outcome.error, 0.005)
        << target.transpose() << ": the full search alone misses by " << full.outcome.error;
    if (from_book.evaluations * 5 < full.evaluations) ++local;
  }
  EXPECT_GE(compared, 12);
  // Most serves are the book's strike refined; the others search in full as before.
  EXPECT_GE(local, compared * 2 / 3) << local << " of " << compared;
}

TEST(ServeBook, MatchesSharingABookPlayAsWithBooksOfTheirOwn) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  const std::uint64_t seeds[] = {3, 4};
  std::vector<std::uint64_t> own;
  for (std::uint64_t s : seeds)
    own.push_back(match::play_match(wrist_config(s), *strategy).event_hash);
  EXPECT_NE(own[0], own[1]);

  // One book, filled by another match first, then by two matches at once.
  const auto shared = ServeBook::for_match(wrist_config(1));
  match::MatchConfig warmup = wrist_config(99);
  warmup.serve_book = shared;
  match::play_match(warmup, *strategy);
  const std::size_t after_warmup = shared->size();
  EXPECT_GT(after_warmup, 0u);  // the robot served, and its serves went through the book

  std::vector<std::uint64_t> with_shared(2);
  std::vector<std::thread> threads;
  for (int k = 0; k < 2; ++k) {
    threads.emplace_back([&, k] {
      const auto s = strategies::Registry::global().create("random", nlohmann::json::object());
      match::MatchConfig c = wrist_config(seeds[k]);
      c.serve_book = shared;
      with_shared[static_cast<std::size_t>(k)] = match::play_match(c, *s).event_hash;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(with_shared, own);
  EXPECT_GE(shared->size(), after_warmup);
}

TEST(ServeBook, AMatchRefusesABookMadeForAnotherConfiguration) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  const match::MatchConfig config = wrist_config(7);
  // Another seed, the same robot and planner: the book fits (the seed is the match's, not the
  // book's, and a book sets its own serve and local_first flags).
  match::MatchConfig reseeded = wrist_config(8);
  reseeded.planner.local_first = true;
  EXPECT_TRUE(ServeBook::for_match(reseeded)->fits(match::planning_model(config), config.planner));
  // Cells of another size serve otherwise.
  EXPECT_FALSE(ServeBook(match::planning_model(config), config.planner, 0.5)
                   .fits(match::planning_model(config), config.planner));

  match::MatchConfig paper_robot = config;
  paper_robot.robot = robot::paper_robot();
  match::MatchConfig paper_preset = config;
  paper_preset.planner = match::match_planner_options(planner::Preset::kPaper);
  match::MatchConfig other_world = config;
  other_world.nominal.flight.kd *= 1.1;
  for (const match::MatchConfig* other : {&paper_robot, &paper_preset, &other_world}) {
    match::MatchConfig c = config;
    c.serve_book = ServeBook::for_match(*other);
    EXPECT_FALSE(c.serve_book->fits(match::planning_model(c), c.planner));
    try {
      match::play_match(c, *strategy);
      ADD_FAILURE() << "a match played with a book made for another configuration";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("serve_book"), std::string::npos) << e.what();
    }
    EXPECT_EQ(c.serve_book->size(), 0u);
  }
}

TEST(ServeBook, APlannerWithoutARefinementServesWithoutIt) {
  // The paper preset has no refinement to take the book's strike to the target, so its matches
  // neither read nor fill the book.
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  match::MatchConfig config = wrist_config(5);
  config.planner = match::match_planner_options(planner::Preset::kPaper);
  config.serve_book = ServeBook::for_match(config);
  int serves = 0;
  struct Serves : match::MatchObserver {
    int* count;
    explicit Serves(int* c) : count(c) {}
    void on_strike_planned(const planner::StrikePlan&, const match::ShotIntent&,
                           const match::StrikePlanInfo& info) override {
      if (info.serve) ++*count;
    }
  } observer(&serves);
  match::play_match(config, *strategy, &observer);
  EXPECT_GT(serves, 0);
  EXPECT_EQ(config.serve_book->size(), 0u);
  // Asked directly, such a book has no serve to give, even for a target it could plan.
  EXPECT_FALSE(config.serve_book->serve_for(planner::Vec2(0.0, 0.6), {}).has_value());
  EXPECT_EQ(config.serve_book->size(), 0u);
}

}  // namespace
