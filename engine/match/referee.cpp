#include "engine/match/referee.hpp"

#include <stdexcept>

namespace pingpong::match {

const char* to_string(Player player) { return player == Player::kRobot ? "robot" : "opponent"; }

std::optional<std::string> validate(const MatchRules& rules) {
  const int b = rules.best_of;
  if (b != 1 && b != 3 && b != 5 && b != 7) {
    return "best_of must be 1, 3, 5 or 7 (got " + std::to_string(b) + ")";
  }
  if (rules.points_to_win < 1) {
    return "points_to_win must be at least 1 (got " + std::to_string(rules.points_to_win) + ")";
  }
  if (rules.win_by < 1) {
    return "win_by must be at least 1 (got " + std::to_string(rules.win_by) + ")";
  }
  if (rules.serves_per_turn < 1) {
    return "serves_per_turn must be at least 1 (got " + std::to_string(rules.serves_per_turn) + ")";
  }
  return std::nullopt;
}

int games_to_win(const MatchRules& rules) { return rules.best_of / 2 + 1; }

Referee::Referee(MatchRules rules, Player first_server)
    : rules_(rules), first_server_(first_server) {
  if (auto error = validate(rules_)) throw std::invalid_argument(*error);
}

Player Referee::first_server_of(int game_index) const {
  return game_index % 2 == 0 ? first_server_ : other(first_server_);
}

Player Referee::server() const {
  const int played = robot_points_ + opponent_points_;
  const int deuce_at = rules_.points_to_win - 1;
  // Turns of service so far in this game: one per serves_per_turn points, then one per point
  // from deuce (at 10–10, 20 points = 10 turns, so the game's first server serves again).
  int turns = played / rules_.serves_per_turn;
  if (robot_points_ >= deuce_at && opponent_points_ >= deuce_at) {
    const int deuce_points = 2 * deuce_at;
    turns = deuce_points / rules_.serves_per_turn + (played - deuce_points);
  }
  const Player first = first_server_of(game());
  return turns % 2 == 0 ? first : other(first);
}

std::pair<int, int> Referee::points() const { return {robot_points_, opponent_points_}; }

int Referee::games_won(Player player) const {
  return player == Player::kRobot ? robot_games_ : opponent_games_;
}

PointResult Referee::award(Player winner_of_point) {
  if (match_over()) throw std::logic_error("Referee::award: the match is over");
  ++points_played_;
  int& mine = winner_of_point == Player::kRobot ? robot_points_ : opponent_points_;
  const int theirs = winner_of_point == Player::kRobot ? opponent_points_ : robot_points_;
  ++mine;

  PointResult result;
  result.point_winner = winner_of_point;
  result.game_over = mine >= rules_.points_to_win && mine - theirs >= rules_.win_by;
  game_over_just_now_ = result.game_over;
  if (!result.game_over) return result;

  finished_.emplace_back(robot_points_, opponent_points_);
  int& games = winner_of_point == Player::kRobot ? robot_games_ : opponent_games_;
  ++games;
  if (games >= games_to_win(rules_)) {
    winner_ = winner_of_point;  // keep the final score in points()
    result.match_over = true;
  } else {
    robot_points_ = 0;
    opponent_points_ = 0;
  }
  return result;
}

void Referee::let() {
  if (match_over()) throw std::logic_error("Referee::let: the match is over");
  ++lets_;
}

ServeCheck judge_serve(double toss_height, bool first_bounce_on_server_half,
                       bool second_bounce_on_receiver_half, bool touched_net) {
  constexpr double kTolerance = 1e-9;  // a toss of exactly 0.16 m computed with rounding [m]
  ServeCheck check;
  if (!(toss_height >= kMinTossHeight - kTolerance)) {  // NaN is a fault too
    check.reason = "toss below 0.16 m";
  } else if (!first_bounce_on_server_half) {
    check.reason = "first bounce not on the server's half";
  } else if (!second_bounce_on_receiver_half) {
    check.reason = "second bounce not on the receiver's half";
  } else if (touched_net) {
    check.let = true;
    check.reason = "let: the serve touched the net";
  } else {
    check.legal = true;
  }
  if (!check.legal && !check.let && touched_net) check.reason += " (and touched the net)";
  return check;
}

}  // namespace pingpong::match
