// The ITTF referee (issue 6): a pure scoring state machine for singles, and the judgement of a
// serve. No physics and no clock: the rally engine tells it who won each point (or that a let
// was called) and asks it who serves next.
//
// Not modelled: the change of ends after each game and, in the deciding game, when a player
// first reaches 5 points (the simulated table is symmetric, so ends do not matter), the expedite
// system, and doubles' receiving order.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pingpong::match {

enum class Player { kRobot, kOpponent };

inline Player other(Player player) {
  return player == Player::kRobot ? Player::kOpponent : Player::kRobot;
}
// "robot", "opponent".
const char* to_string(Player player);

// The scoring rules; the defaults are ITTF's.
struct MatchRules {
  int best_of = 5;          // games in the match: 1, 3, 5 or 7 [-]
  int points_to_win = 11;   // a game is won at this many points... [-]
  int win_by = 2;           // ...with at least this lead [-]
  int serves_per_turn = 2;  // serves before the service changes, until deuce; from deuce
                            // (points_to_win − 1 each, 10–10) it changes every point [-]
};

// nullopt if the rules are valid, else a message that starts with the field at fault
// ("best_of must be 1, 3, 5 or 7 (got 4)").
std::optional<std::string> validate(const MatchRules& rules);
// Games a player must win to take the match: ceil(best_of / 2).
int games_to_win(const MatchRules& rules);

struct PointResult {
  bool game_over = false;   // this point ended the game
  bool match_over = false;  // this point ended the match
  Player point_winner = Player::kRobot;
};

class Referee {
 public:
  // Throws std::invalid_argument (the message of validate) for invalid rules.
  Referee(MatchRules rules, Player first_server);

  const MatchRules& rules() const { return rules_; }

  // Who serves / receives the next point. Within a game the service changes every
  // serves_per_turn points and every point from deuce; the first server of a game is whoever
  // received first in the previous one. Once the match is over: whoever would serve next.
  Player server() const;
  Player receiver() const { return other(server()); }
  // Who serves the first point of game `game_index` (0-based).
  Player first_server_of(int game_index) const;

  // The current game, 0-based. Once the match is over, the last game played.
  int game() const { return static_cast<int>(finished_.size()) - (match_over() ? 1 : 0); }
  // The current game's score, robot first (0–0 right after a game ends; once the match is
  // over, the final game's score).
  std::pair<int, int> points() const;
  // The finished games' scores, robot first, in order.
  const std::vector<std::pair<int, int>>& games() const { return finished_; }
  int games_won(Player player) const;
  // True if the last award ended a game (false before any point; a let leaves it as it is).
  bool game_over_just_now() const { return game_over_just_now_; }
  bool match_over() const { return winner_.has_value(); }
  std::optional<Player> winner() const { return winner_; }
  // Points played in the match (lets excluded).
  int points_played() const { return points_played_; }

  // Scores a point. Throws std::logic_error once the match is over.
  PointResult award(Player winner_of_point);
  // A let: the point is replayed; nothing changes but the let count. Throws std::logic_error
  // once the match is over.
  void let();
  int lets() const { return lets_; }

 private:
  MatchRules rules_;
  Player first_server_;
  int robot_points_ = 0;
  int opponent_points_ = 0;
  std::vector<std::pair<int, int>> finished_;
  int robot_games_ = 0;
  int opponent_games_ = 0;
  std::optional<Player> winner_;
  bool game_over_just_now_ = false;
  int points_played_ = 0;
  int lets_ = 0;
};

// The judgement of a serve (ITTF 2.6, 2.9.1.1).
//   legal: the serve is good and the rally goes on.
//   let:   the serve touched the net but was otherwise good: replay it (Referee::let).
//   neither: a fault, the receiver's point.
// `reason` says why ("" for a legal serve).
struct ServeCheck {
  bool legal = false;
  bool let = false;
  std::string reason;
};

inline constexpr double kMinTossHeight = 0.16;  // ITTF 2.6.2: tossed at least 16 cm [m]

// Checks, in order: the toss (at least kMinTossHeight; a tiny tolerance absorbs rounding), the
// first bounce on the server's half, the second on the receiver's half; a serve failing any of
// them is a fault whether or not it touched the net. A serve passing them that touched the net
// is a let.
ServeCheck judge_serve(double toss_height, bool first_bounce_on_server_half,
                       bool second_bounce_on_receiver_half, bool touched_net);

}  // namespace pingpong::match
