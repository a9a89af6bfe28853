// Tests of the ITTF referee (issue 6): engine/match/referee.{hpp,cpp}, on hand-built point
// sequences.
#include "engine/match/referee.hpp"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace pingpong::match {
namespace {

constexpr Player kR = Player::kRobot;
constexpr Player kO = Player::kOpponent;

using Score = std::pair<int, int>;

// Awards points so that the current game reaches `robot`–`opponent` from its current score:
// the side behind scores (the robot on a tie) until one side has its target, then the other
// catches up. The lead never exceeds 1 until a target is reached, so a target that is not
// itself a finished game is reached without ending the game.
void play_to(Referee& ref, int robot, int opponent) {
  while (ref.points() != Score(robot, opponent)) {
    auto [r, o] = ref.points();
    Player next = r <= o ? kR : kO;
    if (r >= robot) next = kO;
    if (o >= opponent) next = kR;
    ref.award(next);
  }
}

// Wins a whole game for `winner`, 11–0, and returns the result of its last point.
PointResult win_game(Referee& ref, Player winner) {
  PointResult last;
  const int game = ref.game();
  while (ref.game() == game && !ref.match_over()) last = ref.award(winner);
  return last;
}

TEST(RefereeRules, DefaultsAreIttfAndValid) {
  MatchRules rules;
  EXPECT_EQ(rules.best_of, 5);
  EXPECT_EQ(rules.points_to_win, 11);
  EXPECT_EQ(rules.win_by, 2);
  EXPECT_EQ(rules.serves_per_turn, 2);
  EXPECT_FALSE(validate(rules).has_value());
  for (int b : {1, 3, 5, 7}) {
    rules.best_of = b;
    EXPECT_FALSE(validate(rules).has_value()) << b;
  }
}

TEST(RefereeRules, InvalidBestOfIsRejectedNamingTheField) {
  for (int b : {0, 2, 4, 6, 8, 9, -1}) {
    MatchRules rules;
    rules.best_of = b;
    auto error = validate(rules);
    ASSERT_TRUE(error.has_value()) << b;
    EXPECT_EQ(error->rfind("best_of", 0), 0u) << *error;
    EXPECT_NE(error->find(std::to_string(b)), std::string::npos) << *error;
    try {
      Referee ref(rules, kR);
      ADD_FAILURE() << "no throw for best_of " << b;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("best_of", 0), 0u) << e.what();
    }
  }
}

TEST(RefereeRules, OtherInvalidFieldsAreNamed) {
  MatchRules rules;
  rules.points_to_win = 0;
  EXPECT_EQ(validate(rules).value_or("").rfind("points_to_win", 0), 0u);
  rules = MatchRules{};
  rules.win_by = 0;
  EXPECT_EQ(validate(rules).value_or("").rfind("win_by", 0), 0u);
  rules = MatchRules{};
  rules.serves_per_turn = 0;
  EXPECT_EQ(validate(rules).value_or("").rfind("serves_per_turn", 0), 0u);
  EXPECT_THROW(Referee(rules, kR), std::invalid_argument);
}

TEST(Referee, OtherAndNames) {
  EXPECT_EQ(other(kR), kO);
  EXPECT_EQ(other(kO), kR);
  EXPECT_STREQ(to_string(kR), "robot");
  EXPECT_STREQ(to_string(kO), "opponent");
}

TEST(Referee, StartsAtLoveAll) {
  Referee ref(MatchRules{}, kO);
  EXPECT_EQ(ref.game(), 0);
  EXPECT_EQ(ref.points(), Score(0, 0));
  EXPECT_TRUE(ref.games().empty());
  EXPECT_EQ(ref.games_won(kR), 0);
  EXPECT_EQ(ref.games_won(kO), 0);
  EXPECT_FALSE(ref.match_over());
  EXPECT_FALSE(ref.winner().has_value());
  EXPECT_FALSE(ref.game_over_just_now());
  EXPECT_EQ(ref.server(), kO);
  EXPECT_EQ(ref.receiver(), kR);
  EXPECT_EQ(ref.lets(), 0);
}

TEST(Referee, PlainGameElevenFive) {
  Referee ref(MatchRules{}, kR);
  // 16 points: the robot wins 11, the opponent 5; the last point ends the game.
  const std::vector<Player> seq = {kR, kR, kO, kR, kO, kR, kR, kO, kR, kO, kR, kO, kR, kR, kR, kR};
  ASSERT_EQ(seq.size(), 16u);
  for (size_t i = 0; i + 1 < seq.size(); ++i) {
    PointResult r = ref.award(seq[i]);
    EXPECT_EQ(r.point_winner, seq[i]);
    EXPECT_FALSE(r.game_over) << i;
    EXPECT_FALSE(r.match_over) << i;
    EXPECT_FALSE(ref.game_over_just_now());
  }
  EXPECT_EQ(ref.points(), Score(10, 5));
  PointResult r = ref.award(kR);
  EXPECT_TRUE(r.game_over);
  EXPECT_FALSE(r.match_over);
  EXPECT_EQ(r.point_winner, kR);
  EXPECT_TRUE(ref.game_over_just_now());
  ASSERT_EQ(ref.games().size(), 1u);
  EXPECT_EQ(ref.games()[0], Score(11, 5));
  EXPECT_EQ(ref.games_won(kR), 1);
  EXPECT_EQ(ref.games_won(kO), 0);
  EXPECT_EQ(ref.game(), 1);
  EXPECT_EQ(ref.points(), Score(0, 0));
  EXPECT_EQ(ref.points_played(), 16);
  ref.award(kO);
  EXPECT_FALSE(ref.game_over_just_now());
}

TEST(Referee, ElevenTenIsNotAGame) {
  Referee ref(MatchRules{}, kR);
  play_to(ref, 10, 10);
  EXPECT_FALSE(ref.award(kR).game_over);
  EXPECT_EQ(ref.points(), Score(11, 10));
  EXPECT_FALSE(ref.award(kO).game_over);
  EXPECT_EQ(ref.points(), Score(11, 11));
}

TEST(Referee, DeuceTwelveTen) {
  Referee ref(MatchRules{}, kR);
  play_to(ref, 10, 10);
  EXPECT_EQ(ref.game(), 0);
  EXPECT_FALSE(ref.award(kR).game_over);
  PointResult r = ref.award(kR);
  EXPECT_TRUE(r.game_over);
  EXPECT_EQ(ref.games().at(0), Score(12, 10));
}

TEST(Referee, DeuceFifteenThirteenAlternatesServiceEveryPoint) {
  Referee ref(MatchRules{}, kR);
  play_to(ref, 10, 10);
  // 20 points = 10 turns of 2: the game's first server serves at 10–10.
  EXPECT_EQ(ref.server(), kR);
  // 10–10 → 11–10 → 11–11 → 12–11 → 12–12 → 13–12 → 13–13 → 14–13 → 15–13.
  const std::vector<Player> seq = {kR, kO, kR, kO, kR, kO, kR, kR};
  Player expected_server = kR;
  for (size_t i = 0; i < seq.size(); ++i) {
    EXPECT_EQ(ref.server(), expected_server) << "point " << i << " after deuce";
    EXPECT_EQ(ref.receiver(), other(expected_server));
    PointResult r = ref.award(seq[i]);
    EXPECT_EQ(r.game_over, i + 1 == seq.size()) << i;
    expected_server = other(expected_server);
  }
  EXPECT_EQ(ref.games().at(0), Score(15, 13));
  EXPECT_EQ(ref.games_won(kR), 1);
  // The opponent received first in game 0, so serves first in game 1.
  EXPECT_EQ(ref.server(), kO);
}

TEST(Referee, ServiceOrderTwoEachStartingWithFirstServer) {
  Referee ref(MatchRules{}, kO);
  // 11 points with mixed winners (4–7, no game end): the order depends on the count only.
  const std::vector<Player> expected = {kO, kO, kR, kR, kO, kO, kR, kR, kO, kO, kR};
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(ref.server(), expected[i]) << "point " << i;
    ref.award(i % 3 == 0 ? kR : kO);
  }
}

TEST(Referee, ServiceOrderIndependentOfWhoWins) {
  for (Player winner : {kR, kO}) {
    Referee ref(MatchRules{}, kR);
    for (int i = 0; i < 10; ++i) {
      EXPECT_EQ(ref.server(), (i / 2) % 2 == 0 ? kR : kO) << i;
      ref.award(winner);
    }
  }
}

TEST(Referee, FirstServerAlternatesAcrossGames) {
  MatchRules rules;
  rules.best_of = 7;
  Referee ref(rules, kR);
  const std::vector<Player> game_winners = {kR, kO, kR, kO, kR, kO, kR};
  for (size_t g = 0; g < game_winners.size(); ++g) {
    ASSERT_EQ(ref.game(), static_cast<int>(g));
    const Player first = g % 2 == 0 ? kR : kO;
    EXPECT_EQ(ref.first_server_of(static_cast<int>(g)), first);
    EXPECT_EQ(ref.server(), first) << "game " << g;
    ref.award(kO);
    EXPECT_EQ(ref.server(), first);
    ref.award(kO);
    EXPECT_EQ(ref.server(), other(first));
    play_to(ref, 5, 5);
    while (!ref.game_over_just_now()) ref.award(game_winners[g]);
  }
  EXPECT_TRUE(ref.match_over());
  EXPECT_EQ(ref.winner(), kR);
  EXPECT_EQ(ref.games_won(kR), 4);
  EXPECT_EQ(ref.games_won(kO), 3);
}

TEST(Referee, FirstServerAlternatesAfterDeuceGame) {
  Referee ref(MatchRules{}, kO);
  play_to(ref, 10, 10);
  ref.award(kO);  // 10–11, the robot serves (alternating)
  ref.award(kR);  // 11–11
  ref.award(kR);  // 12–11
  ref.award(kR);  // 13–11: robot wins
  EXPECT_EQ(ref.games().at(0), Score(13, 11));
  EXPECT_EQ(ref.game(), 1);
  EXPECT_EQ(ref.server(), kR);
}

struct MatchCase {
  int best_of;
  std::vector<Player> game_winners;
  Player winner;
  int robot_games;
  int opponent_games;
};

TEST(Referee, MatchEndsForEveryBestOf) {
  const std::vector<MatchCase> cases = {
      {1, {kO}, kO, 0, 1},
      {1, {kR}, kR, 1, 0},
      {3, {kR, kR}, kR, 2, 0},
      {3, {kR, kO, kO}, kO, 1, 2},
      {5, {kR, kR, kR}, kR, 3, 0},
      {5, {kO, kR, kO, kR, kR}, kR, 3, 2},
      {5, {kO, kO, kR, kO}, kO, 1, 3},
      {7, {kO, kO, kO, kO}, kO, 0, 4},
      {7, {kR, kO, kR, kO, kR, kO, kO}, kO, 3, 4},
  };
  for (const MatchCase& c : cases) {
    MatchRules rules;
    rules.best_of = c.best_of;
    Referee ref(rules, kR);
    EXPECT_EQ(games_to_win(rules), (c.best_of + 1) / 2);
    for (size_t g = 0; g < c.game_winners.size(); ++g) {
      ASSERT_FALSE(ref.match_over()) << "best of " << c.best_of << ", game " << g;
      PointResult last = win_game(ref, c.game_winners[g]);
      EXPECT_TRUE(last.game_over);
      EXPECT_EQ(last.match_over, g + 1 == c.game_winners.size())
          << "best of " << c.best_of << ", game " << g;
    }
    EXPECT_TRUE(ref.match_over()) << "best of " << c.best_of;
    EXPECT_EQ(ref.winner(), c.winner);
    EXPECT_EQ(ref.games_won(kR), c.robot_games);
    EXPECT_EQ(ref.games_won(kO), c.opponent_games);
    EXPECT_EQ(ref.games().size(), c.game_winners.size());
    EXPECT_EQ(ref.game(), static_cast<int>(c.game_winners.size()) - 1);
    // The final game's score stays visible.
    const Score final_score = c.winner == kR ? Score(11, 0) : Score(0, 11);
    EXPECT_EQ(ref.points(), final_score);
    EXPECT_EQ(ref.games().back(), final_score);
    EXPECT_THROW(ref.award(kR), std::logic_error);
    EXPECT_THROW(ref.award(kO), std::logic_error);
    EXPECT_THROW(ref.let(), std::logic_error);
    EXPECT_EQ(ref.games_won(kR), c.robot_games);  // the throws changed nothing
    EXPECT_EQ(ref.games().size(), c.game_winners.size());
  }
}

TEST(Referee, FullMatchThreeTwoWithScores) {
  Referee ref(MatchRules{}, kO);
  const std::vector<Score> scores = {{11, 5}, {9, 11}, {12, 14}, {11, 3}, {13, 11}};
  for (size_t g = 0; g < scores.size(); ++g) {
    auto [r, o] = scores[g];
    const Player winner = r > o ? kR : kO;
    play_to(ref, winner == kR ? r - 1 : r, winner == kO ? o - 1 : o);
    PointResult last = ref.award(winner);
    EXPECT_TRUE(last.game_over) << g;
    EXPECT_EQ(last.match_over, g + 1 == scores.size()) << g;
  }
  EXPECT_EQ(ref.games(), scores);
  EXPECT_EQ(ref.winner(), kR);
  EXPECT_EQ(ref.games_won(kR), 3);
  EXPECT_EQ(ref.games_won(kO), 2);
  EXPECT_EQ(ref.points_played(), 16 + 20 + 26 + 14 + 24);
}

TEST(Referee, LetsChangeNothingButTheLetCount) {
  Referee ref(MatchRules{}, kR);
  play_to(ref, 3, 2);  // 5 points in: the third turn, the robot serves
  const Player server = ref.server();
  const Score score = ref.points();
  const int played = ref.points_played();
  for (int i = 1; i <= 4; ++i) {
    ref.let();
    EXPECT_EQ(ref.lets(), i);
    EXPECT_EQ(ref.server(), server);
    EXPECT_EQ(ref.points(), score);
    EXPECT_EQ(ref.game(), 0);
    EXPECT_EQ(ref.points_played(), played);
    EXPECT_FALSE(ref.match_over());
  }
  // Lets count across games and do not disturb a just-ended game's flag.
  win_game(ref, kO);
  EXPECT_TRUE(ref.game_over_just_now());
  ref.let();
  EXPECT_TRUE(ref.game_over_just_now());
  EXPECT_EQ(ref.lets(), 5);
  EXPECT_EQ(ref.server(), kO);
}

TEST(Referee, OtherRulesSetsServeOrderAndDeuce) {
  // Old 21-point rules: 5 serves each, deuce at 20–20.
  MatchRules rules;
  rules.best_of = 1;
  rules.points_to_win = 21;
  rules.serves_per_turn = 5;
  Referee ref(rules, kR);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(ref.server(), i < 5 ? kR : kO) << i;
    ref.award(i % 2 == 0 ? kR : kO);
  }
  play_to(ref, 20, 20);
  EXPECT_EQ(ref.server(), kR);  // 40 points = 8 turns
  ref.award(kR);
  EXPECT_EQ(ref.server(), kO);
  EXPECT_FALSE(ref.game_over_just_now());
  ref.award(kR);
  EXPECT_TRUE(ref.match_over());
  EXPECT_EQ(ref.games().at(0), Score(22, 20));
}

TEST(JudgeServe, LegalServe) {
  ServeCheck c = judge_serve(0.30, true, true, false);
  EXPECT_TRUE(c.legal);
  EXPECT_FALSE(c.let);
  EXPECT_EQ(c.reason, "");
  EXPECT_TRUE(judge_serve(0.16, true, true, false).legal);  // exactly 16 cm is enough
}

TEST(JudgeServe, LowTossIsAFault) {
  ServeCheck c = judge_serve(0.15, true, true, false);
  EXPECT_FALSE(c.legal);
  EXPECT_FALSE(c.let);
  EXPECT_NE(c.reason.find("toss"), std::string::npos) << c.reason;
  EXPECT_FALSE(judge_serve(0.0, true, true, false).legal);
  // A low toss that touches the net is still a fault, not a let.
  ServeCheck n = judge_serve(0.10, true, true, true);
  EXPECT_FALSE(n.legal);
  EXPECT_FALSE(n.let);
}

TEST(JudgeServe, WrongBouncesAreFaults) {
  ServeCheck first = judge_serve(0.3, false, true, false);
  EXPECT_FALSE(first.legal);
  EXPECT_FALSE(first.let);
  EXPECT_NE(first.reason.find("first bounce"), std::string::npos) << first.reason;
  ServeCheck second = judge_serve(0.3, true, false, false);
  EXPECT_FALSE(second.legal);
  EXPECT_FALSE(second.let);
  EXPECT_NE(second.reason.find("second bounce"), std::string::npos) << second.reason;
}

TEST(JudgeServe, NetThenLegalLandingIsALet) {
  ServeCheck c = judge_serve(0.3, true, true, true);
  EXPECT_FALSE(c.legal);
  EXPECT_TRUE(c.let);
  EXPECT_NE(c.reason.find("net"), std::string::npos) << c.reason;
}

TEST(JudgeServe, NetThenIllegalLandingIsAFault) {
  for (auto [first, second] : {std::pair{true, false}, std::pair{false, true}}) {
    ServeCheck c = judge_serve(0.3, first, second, true);
    EXPECT_FALSE(c.legal);
    EXPECT_FALSE(c.let);
    EXPECT_NE(c.reason.find("net"), std::string::npos) << c.reason;
  }
}

}  // namespace
}  // namespace pingpong::match
