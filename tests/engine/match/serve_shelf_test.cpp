// The serve books a process's matches share (engine/match/serve_shelf.hpp): a match of a
// configuration asked for before gets that configuration's book, whatever its seed, strategy or
// opponent; another configuration gets a book of its own; the shelf keeps at most its number of
// books and replaces a book grown past its cells; and threads asking at once get one book.
#include "engine/match/serve_shelf.hpp"

#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/match/match.hpp"
#include "engine/robot/robot.hpp"
#include "tests/engine/match/wrist_config.hpp"

namespace {

using namespace pingpong;
using match::ServeShelf;

using pingpong::testing::wrist_config;

TEST(ServeShelf, AConfigurationAskedForAgainGetsItsBook) {
  ServeShelf shelf;
  const auto first = shelf.book_for(wrist_config(1));
  ASSERT_NE(first, nullptr);
  match::MatchConfig other = wrist_config(2);  // another seed, opponent and sensing
  other.opponent = match::advanced();
  other.sensing.mode = match::Sensing::kCamera;
  EXPECT_EQ(shelf.book_for(other), first);
  EXPECT_TRUE(first->fits(match::planning_model(other), other.planner));
  EXPECT_EQ(shelf.size(), 1u);
}

TEST(ServeShelf, AnotherConfigurationGetsABookOfItsOwn) {
  ServeShelf shelf;
  const auto wrist = shelf.book_for(wrist_config(1));
  match::MatchConfig paper_robot = wrist_config(1);
  paper_robot.robot = robot::paper_robot();
  match::MatchConfig draggier = wrist_config(1);
  draggier.nominal.flight.kd *= 1.1;
  const auto a = shelf.book_for(paper_robot);
  const auto b = shelf.book_for(draggier);
  EXPECT_NE(a, wrist);
  EXPECT_NE(b, wrist);
  EXPECT_NE(a, b);
  EXPECT_TRUE(a->fits(match::planning_model(paper_robot), paper_robot.planner));
  EXPECT_TRUE(b->fits(match::planning_model(draggier), draggier.planner));
  EXPECT_EQ(shelf.size(), 3u);
  EXPECT_EQ(shelf.book_for(wrist_config(7)), wrist);
}

TEST(ServeShelf, KeepsAtMostItsBooksDroppingTheLeastRecentlyAskedFor) {
  ServeShelf shelf(2);
  match::MatchConfig b_config = wrist_config(1), c_config = wrist_config(1);
  b_config.nominal.flight.kd *= 1.1;
  c_config.nominal.flight.kd *= 1.2;
  const auto a = shelf.book_for(wrist_config(1));
  const auto b = shelf.book_for(b_config);
  EXPECT_EQ(shelf.book_for(wrist_config(2)), a);  // a is now the more recent
  const auto c = shelf.book_for(c_config);        // b is dropped
  EXPECT_EQ(shelf.size(), 2u);
  EXPECT_EQ(shelf.book_for(wrist_config(3)), a);
  EXPECT_EQ(shelf.book_for(c_config), c);
  const auto b_again = shelf.book_for(b_config);
  EXPECT_NE(b_again, b);
  EXPECT_TRUE(b_again->fits(match::planning_model(b_config), b_config.planner));
}

TEST(ServeShelf, ABookGrownPastItsCellsIsReplacedAndStaysWithItsMatches) {
  ServeShelf shelf(4, 1);
  const auto first = shelf.book_for(wrist_config(1));
  EXPECT_EQ(shelf.book_for(wrist_config(2)), first);  // empty: kept
  ASSERT_TRUE(first->serve_for(planner::Vec2(0.1, 0.9), {}).has_value());
  ASSERT_TRUE(first->serve_for(planner::Vec2(-0.5, 0.3), {}).has_value());
  ASSERT_EQ(first->size(), 2u);
  const auto second = shelf.book_for(wrist_config(3));
  EXPECT_NE(second, first);
  EXPECT_EQ(second->size(), 0u);
  EXPECT_EQ(shelf.size(), 1u);
  EXPECT_EQ(first->size(), 2u);  // the old book still serves whoever holds it
}

TEST(ServeShelf, ThreadsAskingAtOnceGetOneBook) {
  ServeShelf shelf;
  std::vector<std::shared_ptr<match::ServeBook>> got(8);
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < got.size(); ++k) {
    threads.emplace_back([&, k] { got[k] = shelf.book_for(wrist_config(k)); });
  }
  for (auto& t : threads) t.join();
  for (const auto& book : got) EXPECT_EQ(book, got.front());
  EXPECT_EQ(shelf.size(), 1u);
}

}  // namespace
