// A whole simulated match (issue 6): the rally state machine that plays the robot (strategy →
// strike planner → actuator → world) against the simulated opponent, scored by the ITTF referee,
// reporting every event to an observer. Pure engine: no I/O, no clock; every random draw comes
// from generators seeded from MatchConfig::seed, so a match replays bit for bit from its seed.
//
// The rally, and its simplifications, are documented at the top of match.cpp.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/match/intent.hpp"
#include "engine/match/opponent.hpp"
#include "engine/match/referee.hpp"
#include "engine/match/robot_turn.hpp"
#include "engine/physics/types.hpp"
#include "engine/planner/strike_planner.hpp"
#include "engine/robot/actuator.hpp"
#include "engine/world/world.hpp"

namespace pingpong::match {

class ServeBook;

// The planner options a match uses by default: the default preset with compensation on (the
// world is not the planner's linear model, and a match is played in the world) and the
// robustness term at weight 1 (strikes robust to the robot's actuator error); for the default
// preset, a swarm of 24 × 12 with up to 4 restarts (match.cpp says why).
planner::PlannerOptions match_planner_options(planner::Preset preset = planner::Preset::kDefault);

struct MatchConfig {
  MatchRules rules;
  OpponentProfile opponent = beginner();
  world::WorldCoefficients nominal;  // the world's coefficients before the per-match variation
  double world_variation = 0.03;     // relative sd of each coefficient, drawn once per match [-]
  // The robot: the paper's 3-DOF robot here; the interfaces (CLI, server) default to the wrist.
  robot::RobotModel robot = robot::paper_robot();
  // How the robot senses the incoming ball: cameras and a filter by default (MODEL §9), or the
  // ball's state read directly (robot_turn.hpp). The robot's own toss before its serve is always
  // read directly with sensing.state's noise (it knows what it threw).
  SensingConfig sensing;
  robot::ActuatorErrorModel actuator{0.002, physics::Vec3::Constant(0.05),
                                     physics::Vec3::Constant(0.005)};  // [s], [m/s], [m]
  // The planner's options; each strike's PSO seed is drawn from the match's planner stream (the
  // `seed` member here is ignored).
  planner::PlannerOptions planner = match_planner_options();
  std::vector<planner::Objective> coach_objectives;  // appended to every intent (cap 16 terms)
  Player first_server = Player::kOpponent;
  std::uint64_t seed = 1;
  // A monotonic clock in seconds, injected by the caller (the engine reads no clock itself).
  // When set, each strike's planning wall time is measured with it (StrikePlanInfo::plan_time);
  // it never changes what is played.
  std::function<double()> clock;
  // The robot's serves worked out so far (serve_book.hpp), shared by matches of the same
  // configuration (ServeBook::for_match of it); none: the match keeps a book of its own. Like the
  // clock it never changes what is played, only how soon: it must be made for this
  // configuration's robot, actuator, nominal world and planner options, and play_match throws
  // std::invalid_argument naming `serve_book` when it was not (ServeBook::fits).
  std::shared_ptr<ServeBook> serve_book;
};

// What the robot plans with in a match of `config`: the world at its nominal coefficients
// (integrated at a looser tolerance and longer steps than the world's own, match.cpp), the table,
// its robot, and its actuator's errors as the robustness term's σ.
planner::StrikeModel planning_model(const MatchConfig& config);

// Why a point ended. The winner is in the PointEvent; the same reason may go either way (a net
// by the robot is the opponent's point, and vice versa).
enum class PointReason {
  kNoFeasibleStrike,  // the planner found no feasible strike for the robot
  kRobotMiss,         // the executed racket missed the ball (off the racket, no meeting, …)
  kNet,               // the struck ball hit the net
  kOut,               // the struck ball landed off the table (or did not come down)
  kWrongHalf,         // the struck ball's first bounce was on the striker's own half
  kDoubleBounce,      // the ball bounced twice on the robot's half before the racket met it
  kFailedServe,       // a fault: judge_serve said no, or no legal serve could be solved
  kOpponentMiss,      // the opponent did not return it (decide_return, or too fast to react)
  kOpponentError,     // the opponent tried, but no return shot could be solved
  kRallyCap,          // the rally reached kMaxStrikesPerRally strikes
};
// "no_feasible_strike", "robot_miss", "net", "out", "wrong_half", "double_bounce",
// "failed_serve", "opponent_miss", "opponent_error", "rally_cap".
const char* to_string(PointReason reason);

// Strikes (both players', serves included) after which a rally ends as the server's point.
inline constexpr int kMaxStrikesPerRally = 60;
// Display sampling of trajectories [s].
inline constexpr double kDisplayStep = 0.01;

// A ball on its way to the robot, at its bounce on the robot's half.
struct BallIncoming {
  int rally_index = 0;
  int strike_in_rally = 0;          // the robot's strikes so far in this rally
  std::vector<double> times;        // [s] from the sender's strike, every kDisplayStep, to the bounce
  std::vector<physics::Vec3> positions;  // the world's true trajectory at `times` [m]
  physics::BallState truth;         // just after the bounce (t = 0 of the plan)
  physics::BallState observed;      // the robot's estimate just after the bounce (state mode:
                                    // its second observation); what it struck from
  double lead_time = 0.0;           // sender's strike to the bounce [s]
  double observed_bounce_time = 0.0;  // the bounce as the robot estimated it [s]
  // Camera sensing: the frames the robot used (times from the sender's strike) and its filter's
  // estimate after each (the estimated path and its uncertainty). Empty in state sensing.
  std::vector<world::Frame> frames;
  std::vector<TrackPoint> track;
  // The robot's own toss before its serve: `times` run from the release (the plan's t = 0) over
  // the toss, `truth` is the released ball and lead_time is 0.
  bool serve = false;
};

// What the executed strike did.
struct StrikeExecuted {
  int rally_index = 0;
  int strike_in_rally = 0;
  bool hit = false;
  world::Miss miss = world::Miss::kNone;
  double contact_time = 0.0;                      // after the bounce [s]
  physics::Vec3 contact_point = physics::Vec3::Zero();
  planner::Vec2 racket_angles = planner::Vec2::Zero();       // the face's (ψ, θ) as executed [rad]
  physics::Vec3 racket_normal = physics::Vec3::UnitY();      // n(ψ, θ) as executed
  bool landed = false;
  bool hit_net = false;
  planner::Vec2 landing = planner::Vec2::Zero();  // [m]
  bool on_opponent_half = false;
  planner::Vec2 target = planner::Vec2::Zero();   // the intent's target [m]
  std::vector<double> times;            // [s] after the contact, every kDisplayStep (hit only)
  std::vector<physics::Vec3> positions;  // the struck ball's true flight until it lands [m]
};

// A ball meeting the table plane or the floor where the referee looks at it.
struct BallLanded {
  int rally_index = 0;
  Player struck_by = Player::kRobot;
  planner::Vec2 position = planner::Vec2::Zero();  // [m]
  physics::Side side = physics::Side::kRobot;
  bool on_table = false;
};

struct PointEvent {
  int rally_index = 0;
  Player winner = Player::kRobot;
  PointReason reason = PointReason::kRobotMiss;
  std::string reason_text;      // to_string(reason)
  std::string detail;           // a short human explanation ("off racket", "too fast to react")
  std::pair<int, int> score;    // the game's score after the point, robot first
  std::pair<int, int> games;    // games won after the point, robot first
};

struct RobotLosses {
  int infeasible = 0, missed = 0, out = 0, net = 0;
};

// About one planned strike of the robot (serve or return).
struct StrikePlanInfo {
  int rally_index = 0;
  int strike_in_rally = 0;   // the robot's strikes before this one in the rally
  bool serve = false;
  double plan_time = 0.0;    // wall time of the planning (both observations) [s]; 0 without a clock
  long evaluations = 0;      // cost evaluations, over every plan made for this strike
  bool replanned = false;    // the plan played is not the first one made
  Sensing sensing = Sensing::kState;  // the serve's toss is read directly
  int frames = 0;            // camera frames behind the estimate it struck from
  int plans = 1;             // plans made for this strike
  std::optional<EstimateError> estimate_error;  // at the strike, when one was committed
};

// What the caller may change between rallies (MatchObserver::before_rally). Applied from the
// rally about to start.
struct RallyControl {
  bool stop = false;  // end the match now: on_match_over comes with summary.stopped
  std::optional<std::vector<planner::Objective>> coach_objectives;  // replaces the coach's terms
  const ShotChooser* strategy = nullptr;  // replaces the strategy; must outlive the match
};

struct GameOver {
  int game_index = 0;
  std::pair<int, int> score;    // robot first
  std::pair<int, int> games;    // games won so far, robot first
};

struct MatchSummary {
  Player winner = Player::kRobot;
  std::vector<std::pair<int, int>> games;  // robot first
  int rallies = 0;
  int robot_strikes = 0;           // strikes the robot executed (planned feasible)
  int robot_returns_on_table = 0;  // of them, landed on the opponent's half
  double mean_landing_error = 0.0; // robot strikes that landed, vs their targets [m]
  // The robot's rally points lost, by cause (serves not counted): no feasible plan
  // (no_feasible_strike), a racket that missed the ball (robot_miss, double_bounce), a ball off
  // the table or on its own half (out, wrong_half), the net.
  RobotLosses robot_losses;
  // Medians over the robot's committed rally strikes of the estimate's error at the strike
  // (robot_turn.hpp's EstimateError), and of the plans made per strike. Zero without strikes.
  EstimateError median_estimate_error;
  double median_plans = 0.0;
  int robot_points = 0, opponent_points = 0;
  std::uint64_t event_hash = 0;    // FNV-1a over a canonical text of every event
  bool stopped = false;            // stopped by before_rally or stop_now; `winner` is then the leader (or
                                   // the robot on a tie) and the match is not over
};

// Receives the match's events, in order. Every method is a no-op by default.
class MatchObserver {
 public:
  virtual ~MatchObserver();
  virtual void on_match_started(const MatchConfig& /*config*/) {}
  // Before every rally (lets included), before on_rally_started: a chance to stop the match or
  // change the coach's objectives or the strategy from this rally on.
  virtual void before_rally(int /*rally_index*/, RallyControl& /*control*/) {}
  // Polled before every stroke of a rally after its serve: true ends the match at once, the rally
  // unscored (on_match_over comes with summary.stopped), so a stop waits for one stroke at most,
  // not for the rest of a long rally.
  virtual bool stop_now() { return false; }
  virtual void on_rally_started(int /*rally_index*/, Player /*server*/) {}
  virtual void on_ball_incoming(const BallIncoming& /*ball*/) {}
  // `intent`: the strategy's, with the coach's objectives appended (what was planned).
  virtual void on_strike_planned(const planner::StrikePlan& /*plan*/, const ShotIntent& /*intent*/,
                                 const StrikePlanInfo& /*info*/) {}
  virtual void on_strike_executed(const StrikeExecuted& /*strike*/) {}
  virtual void on_ball_landed(const BallLanded& /*landing*/) {}
  virtual void on_point(const PointEvent& /*point*/) {}
  virtual void on_game_over(const GameOver& /*game*/) {}
  virtual void on_match_over(const MatchSummary& /*summary*/) {}
};

// Plays a whole match. Throws std::invalid_argument for invalid rules (validate's message) and for
// a config.serve_book that does not fit the match (ServeBook::fits; the message names serve_book).
MatchSummary play_match(const MatchConfig& config, const ShotChooser& strategy,
                        MatchObserver* observer = nullptr);

}  // namespace pingpong::match
