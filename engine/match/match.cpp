// The rally state machine (issue 6). A rally, step by step, and what is simplified:
//
// Serve.
// - The opponent serves from behind its end line: the ball leaves the racket at (x, 1.6, 0.3),
//   x uniform in [−0.4, 0.4], after a toss whose height is drawn uniformly in [0.16, 0.40] m (the
//   toss itself is not flown; its height goes to judge_serve). choose_shot draws the spin and the
//   second bounce (on the robot's half, placement error included); the first bounce's depth is
//   the first of 0.9, 0.6, 0.45, 0.3 m for which solve_serve (in the true world) converges. An
//   aimed second bounce off the table is a fault (failed_serve); a solve that fails for an aim on
//   the table is redrawn (at most kServeAttempts times: a numerical failure is not the server's
//   fault), then a fault.
// - The robot serves with the planner's serve mode: the strategy chooses its intent with
//   robot_serving = true (the target is the serve's second landing); the robot tosses the ball
//   0.20 m up from (x, −1.45, 0.30), x in line with the target (|x| ≤ 0.6 m); the planner (serve
//   mode, from its observation of the toss, the racket at rest at the ready pose) finds a strike
//   that bounces on the robot's half and lands at the target; it is executed with actuator error
//   by world::execute_strike in the true world. No feasible serve, or a racket that misses the
//   toss, is a failed serve. A serve does not count as a robot strike in the summary
//   (robot_strikes counts the robot's returns).
// - Both serves fly in the true world and are judged by judge_serve (first bounce on the server's
//   half, second on the receiver's, a net touch). The simulator ends a flight at the net, so a
//   serve that touches the net never lands legally: lets are handled but do not happen.
//
// The robot's turn. The ball's first event after the sender's strike must be a bounce on the
// robot's half (net, floor, a bounce on the sender's own half: the robot's point). Then
// robot_turn.hpp's robot_turn, the one turn matches and drills share: by default camera frames
// from the sender's strike, a ball filter, a first plan once the estimate is worth moving on,
// replans while the frames show the swing in force would no longer land where planned, and a
// commit 30 ms before the strike; or (sensing "state") the two direct observations. No plan:
// no_feasible_strike. Else world::execute_strike with the true post-bounce state and actuator
// error by robot::apply. A miss is robot_miss (double_bounce when the ball fell back on the
// table first); then the struck ball's first event decides: net, out (floor or no landing
// within 3 s), wrong_half. The summary counts the robot's rally losses by cause.
//
// The opponent's turn. decide_return on the state just after the ball's bounce on their half
// (one draw, whatever follows). The opponent meets the ball at its world trajectory 0.15 s after
// that bounce (or halfway to its next event, if sooner): a simplification of footwork. If that is
// sooner than profile.reaction after the robot's strike, they miss too (opponent_miss); so does a
// ball they decline. Otherwise choose_shot + solve_shot from the meeting point in the true world
// (the opponent plays the true world; their error is the profile's placement error); no solution:
// opponent_error. The context the strategy sees reports the opponent where they last struck the
// ball (their stance before their first stroke); return_probability uses the profile's stance.
//
// A rally of kMaxStrikesPerRally strikes (serves included) ends as the server's point
// (rally_cap). Not ITTF (a real rally goes on); it bounds the time a rally can take.
//
// Determinism: independent generators, each Rng(seed ^ a constant), for the world's variation,
// the sensors, the actuator, the opponent, the strategy and the planner's per-strike PSO seeds.
// The event hash is FNV-1a 64 over one canonical text line per event (numbers printed with 17
// significant digits); the display samples are not part of it (they are only computed when an
// observer is attached, and are a function of the hashed states anyway).
#include "engine/match/match.hpp"
#include "engine/match/robot_turn.hpp"
#include "engine/match/serve_book.hpp"

#include "engine/physics/world_flight.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "engine/physics/simulator.hpp"

namespace pingpong::match {

ShotChooser::~ShotChooser() = default;
MatchObserver::~MatchObserver() = default;

// The robot's own model of the flight (its prediction of the bounce, the compensation's world
// walk, the camera's check of a swing) is integrated looser than the world itself: at 3e-7 a step
// and steps of up to 0.2 s it stays within 8.2e-7 m (states) and 3.9e-7 m (landings) of a 1e-12
// reference over world_flight_test's eight flights, in half the steps of the world's own 1e-8 and
// 50 ms (1.6e-8 m); against the real ball its error is the coefficients' few per cent. Measured
// in docs/speed-2.md: camera matches 1.05–1.10× the rallies per CPU second, state 1.01–1.04×.
constexpr double kModelTolerance = 3e-7;
constexpr double kModelMaxStep = 0.2;  // [s]

planner::StrikeModel planning_model(const MatchConfig& config) {
  planner::StrikeModel model;
  model.world = config.nominal.flight;
  model.world.tolerance = std::max(model.world.tolerance, kModelTolerance);
  model.world.max_step = std::max(model.world.max_step, kModelMaxStep);
  model.racket = config.nominal.racket;
  model.table = physics::TableParams{};
  model = planner::with_robot(model, config.robot);
  model.sensitivity_sigma.head<4>() =
      Eigen::Vector4d(config.actuator.timing, config.actuator.velocity.x(),
                      config.actuator.velocity.y(), config.actuator.velocity.z());
  return model;
}

planner::PlannerOptions match_planner_options(planner::Preset preset) {
  planner::PlannerOptions options = planner::preset_options(preset);
  options.compensate = true;
  options.robustness = 1.0;
  if (preset == planner::Preset::kDefault) {
    // A wider, shorter swarm with one restart more than the preset's 20 × 20 and 3: a match's
    // plans are mostly for targets out of reach, where the restarts, not a swarm's last
    // iterations, find the better strikes. Measured in matches (docs/speed-2.md, "The match's
    // swarm"): the same points won at 1.15–1.19× the rallies per CPU second with state sensing
    // and 1.12–1.13× with the camera, on seed sets the shape was not chosen on.
    options.swarm = 24;
    options.iterations = 12;
    options.max_restarts = 4;
  }
  return options;
}

const char* to_string(PointReason reason) {
  switch (reason) {
    case PointReason::kNoFeasibleStrike: return "no_feasible_strike";
    case PointReason::kRobotMiss: return "robot_miss";
    case PointReason::kNet: return "net";
    case PointReason::kOut: return "out";
    case PointReason::kWrongHalf: return "wrong_half";
    case PointReason::kDoubleBounce: return "double_bounce";
    case PointReason::kFailedServe: return "failed_serve";
    case PointReason::kOpponentMiss: return "opponent_miss";
    case PointReason::kOpponentError: return "opponent_error";
    case PointReason::kRallyCap: return "rally_cap";
  }
  return "unknown";
}

namespace {

using physics::BallState;
using physics::Side;
using physics::TrajectoryEvent;
using physics::Vec3;
using planner::Vec2;

// Stream constants: each generator is Rng(seed ^ constant).
constexpr std::uint64_t kWorldStream = 0x5157'4f52'4c44'0001ULL;
constexpr std::uint64_t kSensorStream = 0x5345'4e53'4f52'0002ULL;
constexpr std::uint64_t kActuatorStream = 0x4143'5455'4154'0003ULL;
constexpr std::uint64_t kOpponentStream = 0x4f50'504f'4e45'0004ULL;
constexpr std::uint64_t kStrategyStream = 0x5354'5241'5445'0005ULL;
constexpr std::uint64_t kPlannerStream = 0x504c'414e'4e45'0006ULL;

constexpr int kServeAttempts = 4;
constexpr double kServeDepths[] = {0.9, 0.6, 0.45, 0.3};  // |y| of the first bounce [m]
constexpr double kOpponentMeetDelay = 0.15;  // bounce on their half → their stroke [s]
constexpr double kTossDisplayTime = 0.4;     // the toss shown to a viewer [s]
constexpr int kMaxLetsInARow = 8;            // then the serve counts as a fault

Side side_of_player(Player p) { return p == Player::kRobot ? Side::kRobot : Side::kOpponent; }

// One canonical text line per event.
class Line {
 public:
  explicit Line(std::string_view event) : text_(event) {}
  Line& operator<<(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, " %.17g", v);
    text_ += buf;
    return *this;
  }
  Line& operator<<(int v) { return *this << static_cast<long long>(v); }
  Line& operator<<(long long v) {
    text_ += ' ';
    text_ += std::to_string(v);
    return *this;
  }
  Line& operator<<(std::uint64_t v) {
    text_ += ' ';
    text_ += std::to_string(v);
    return *this;
  }
  Line& operator<<(bool v) { return *this << (v ? "1" : "0"); }
  Line& operator<<(const char* s) {
    text_ += ' ';
    text_ += s;
    return *this;
  }
  Line& operator<<(const std::string& s) { return *this << s.c_str(); }
  Line& operator<<(const Vec3& v) { return *this << v.x() << v.y() << v.z(); }
  Line& operator<<(const Vec2& v) { return *this << v.x() << v.y(); }
  Line& operator<<(const BallState& b) { return *this << b.position << b.velocity << b.spin; }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

class Fnv1a {
 public:
  void add(const std::string& text) {
    for (const char c : text) {
      hash_ ^= static_cast<unsigned char>(c);
      hash_ *= 0x100000001b3ULL;
    }
    hash_ ^= static_cast<unsigned char>('\n');
    hash_ *= 0x100000001b3ULL;
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

// How a rally ended.
struct RallyEnd {
  bool let = false;
  bool stopped = false;  // MatchObserver::stop_now: the rally is abandoned, unscored
  Player winner = Player::kRobot;
  PointReason reason = PointReason::kRobotMiss;
  std::string detail;
};

RallyEnd point_to(Player winner, PointReason reason, std::string detail) {
  return RallyEnd{false, false, winner, reason, std::move(detail)};
}

// A ball in flight: its true trajectory from the sender's strike (t = 0 there), and the index of
// its (legal) bounce on the receiver's half.
struct Flight {
  physics::Trajectory trajectory;
  std::size_t bounce = 0;
};

class MatchEngine {
 public:
  MatchEngine(const MatchConfig& config, const ShotChooser& strategy, MatchObserver* observer)
      : config_(config),
        strategy_(&strategy),
        observer_(observer),
        coach_objectives_(config.coach_objectives),
        referee_(config.rules, config.first_server),
        world_rng_(config.seed ^ kWorldStream),
        sensor_rng_(config.seed ^ kSensorStream),
        actuator_rng_(config.seed ^ kActuatorStream),
        opponent_rng_(config.seed ^ kOpponentStream),
        strategy_rng_(config.seed ^ kStrategyStream),
        planner_rng_(config.seed ^ kPlannerStream) {
    truth_ = world::vary(config.nominal, world_rng_, config.world_variation);
    sim_.model = physics::FlightModelKind::kWorld;
    sim_.world = truth_.flight;
    sim_.table_contact = truth_.table;
    sim_.table = table_;
    sim_.duration = 3.0;
    model_ = planning_model(config);
    if (config.serve_book && !config.serve_book->fits(model_, config.planner)) {
      // A book for another robot, world or planner would change the serves.
      throw std::invalid_argument(
          "serve_book: made for another planning model or other planner options than this "
          "match's (ServeBook::for_match of the match's configuration makes one that fits)");
    }
    serve_book_ =
        config.serve_book ? config.serve_book : std::make_shared<ServeBook>(model_, config.planner);
    actuator_ = robot::with_wrist_errors(config.actuator, config.robot);
    turn_config_.truth = truth_;
    turn_config_.sensing = config.sensing;
    turn_config_.actuator = config.actuator;  // robot_turn adds the wrist's errors
    turn_config_.model = model_;
    turn_config_.planner = config.planner;
    turn_config_.coach_objectives = config.coach_objectives;
  }

  MatchSummary run() {
    record(Line("match_started") << config_.seed << config_.rules.best_of << config_.opponent.name
                                 << to_string(config_.first_server) << truth_.flight.kd
                                 << truth_.flight.km << truth_.table.restitution
                                 << truth_.table.friction << truth_.racket.restitution
                                 << truth_.racket.friction);
    if (observer_) observer_->on_match_started(config_);
    int lets_in_a_row = 0;
    bool stopped = false;
    while (!referee_.match_over()) {
      const Player server = referee_.server();
      rally_ = referee_.points_played();
      if (observer_) {
        RallyControl control;
        observer_->before_rally(rally_, control);
        if (control.coach_objectives) {
          coach_objectives_ = std::move(*control.coach_objectives);
          if (coach_objectives_.size() > planner::kMaxObjectives) {
            coach_objectives_.resize(planner::kMaxObjectives);
          }
          turn_config_.coach_objectives = coach_objectives_;
          Line changed("objectives_changed");
          changed << rally_ << static_cast<int>(coach_objectives_.size());
          record(changed);
        }
        if (control.strategy != nullptr && control.strategy != strategy_) {
          strategy_ = control.strategy;
          record(Line("strategy_changed") << rally_);
        }
        if (control.stop) {
          record(Line("stopped") << rally_);
          stopped = true;
          break;
        }
      }
      record(Line("rally_started") << rally_ << to_string(server));
      if (observer_) observer_->on_rally_started(rally_, server);
      RallyEnd end = play_rally(server);
      if (end.stopped) {
        record(Line("stopped") << rally_ << strikes_);
        stopped = true;
        break;
      }
      if (end.let && ++lets_in_a_row <= kMaxLetsInARow) {
        record(Line("let") << rally_);
        referee_.let();
        continue;
      }
      if (end.let) end = point_to(other(server), PointReason::kFailedServe, "too many lets");
      lets_in_a_row = 0;
      award(end);
    }
    MatchSummary summary;
    summary.stopped = stopped;
    if (const auto winner = referee_.winner()) {
      summary.winner = *winner;
    } else {
      const int robot_games = referee_.games_won(Player::kRobot);
      const int opponent_games = referee_.games_won(Player::kOpponent);
      summary.winner = robot_games != opponent_games
                           ? (robot_games > opponent_games ? Player::kRobot : Player::kOpponent)
                           : (robot_points_ >= opponent_points_ ? Player::kRobot : Player::kOpponent);
    }
    summary.games = referee_.games();
    summary.rallies = referee_.points_played();
    summary.robot_strikes = robot_strikes_;
    summary.robot_returns_on_table = robot_returns_on_table_;
    summary.mean_landing_error = landed_ > 0 ? landing_error_sum_ / landed_ : 0.0;
    summary.robot_points = robot_points_;
    summary.opponent_points = opponent_points_;
    summary.robot_losses = losses_;
    summary.median_estimate_error = median_error(estimate_errors_);
    summary.median_plans = plans_.empty() ? 0.0 : quantile(plans_, 0.5);
    Line last("match_over");
    last << to_string(summary.winner) << summary.rallies << summary.robot_strikes
         << summary.robot_returns_on_table << summary.mean_landing_error;
    for (const auto& g : summary.games) last << g.first << g.second;
    last << losses_.infeasible << losses_.missed << losses_.out << losses_.net;
    record(last);
    summary.event_hash = hash_.value();
    if (observer_) observer_->on_match_over(summary);
    return summary;
  }

 private:
  void record(const Line& line) { hash_.add(line.text()); }

  void award(const RallyEnd& end) {
    const PointResult result = referee_.award(end.winner);
    (end.winner == Player::kRobot ? robot_points_ : opponent_points_) += 1;
    PointEvent point;
    point.rally_index = rally_;
    point.winner = end.winner;
    point.reason = end.reason;
    point.reason_text = to_string(end.reason);
    point.detail = end.detail;
    point.score = result.game_over ? referee_.games().back() : referee_.points();
    point.games = {referee_.games_won(Player::kRobot), referee_.games_won(Player::kOpponent)};
    record(Line("point") << rally_ << to_string(end.winner) << point.reason_text << end.detail
                         << point.score.first << point.score.second);
    if (observer_) observer_->on_point(point);
    if (result.game_over) {
      GameOver game;
      game.game_index = static_cast<int>(referee_.games().size()) - 1;
      game.score = referee_.games().back();
      game.games = point.games;
      record(Line("game_over") << game.game_index << game.score.first << game.score.second);
      if (observer_) observer_->on_game_over(game);
    }
  }

  RallyEnd play_rally(Player server) {
    strikes_ = 0;
    robot_strikes_in_rally_ = 0;
    opponent_position_ = config_.opponent.stance;
    Flight flight;
    if (server == Player::kOpponent) {
      if (auto end = opponent_serve(&flight)) return *end;
    } else {
      if (auto end = robot_serve(&flight)) return *end;
    }
    Player receiver = other(server);
    while (true) {
      if (observer_ && observer_->stop_now()) {
        RallyEnd stop;
        stop.stopped = true;
        return stop;
      }
      if (strikes_ >= kMaxStrikesPerRally) {
        return point_to(server, PointReason::kRallyCap,
                        std::to_string(kMaxStrikesPerRally) + " strikes");
      }
      if (receiver == Player::kRobot) {
        if (auto end = robot_turn(&flight)) return *end;
      } else {
        if (auto end = opponent_turn(&flight)) return *end;
      }
      receiver = other(receiver);
    }
  }

  void landed(Player struck_by, const TrajectoryEvent& ev) {
    BallLanded landing;
    landing.rally_index = rally_;
    landing.struck_by = struck_by;
    landing.position = ev.state.position.head<2>();
    landing.side = ev.side;
    landing.on_table = ev.on_table;
    record(Line("ball_landed") << rally_ << to_string(struck_by) << landing.position
                               << physics::to_string(ev.side) << ev.on_table
                               << physics::to_string(ev.type));
    if (observer_) observer_->on_ball_landed(landing);
  }

  // The first event of a (non-serve) stroke by `striker`: a bounce on the receiver's half on
  // the table, else the receiver's point.
  std::optional<RallyEnd> check_return(Player striker, const physics::Trajectory& trajectory) {
    const Player receiver = other(striker);
    if (trajectory.events.empty()) {
      return point_to(receiver, PointReason::kOut, "did not come down");
    }
    const TrajectoryEvent& ev = trajectory.events.front();
    if (ev.type == TrajectoryEvent::Type::kNet) return point_to(receiver, PointReason::kNet, "");
    landed(striker, ev);
    if (ev.type == TrajectoryEvent::Type::kFloor || !ev.on_table) {
      return point_to(receiver, PointReason::kOut, "");
    }
    if (ev.side == side_of_player(striker)) {
      return point_to(receiver, PointReason::kWrongHalf, "");
    }
    return std::nullopt;
  }

  // Judges a serve's flight; on a legal serve `flight->bounce` is its second bounce.
  std::optional<RallyEnd> judge(Player server, double toss_height, Flight* flight) {
    const auto& events = flight->trajectory.events;
    const Side own = side_of_player(server);
    bool touched_net = false;
    for (std::size_t i = 0; i < events.size() && i < 2; ++i) {
      if (events[i].type == TrajectoryEvent::Type::kNet) touched_net = true;
      else landed(server, events[i]);
    }
    auto is_bounce_on = [&](std::size_t i, bool own_half) {
      return i < events.size() && events[i].type == TrajectoryEvent::Type::kBounce &&
             events[i].on_table && ((events[i].side == own) == own_half);
    };
    const ServeCheck check = judge_serve(toss_height, is_bounce_on(0, true),
                                         is_bounce_on(1, false), touched_net);
    record(Line("serve") << rally_ << to_string(server) << toss_height << check.legal << check.let
                         << check.reason);
    if (check.let) return RallyEnd{true, false, server, PointReason::kFailedServe, "let"};
    if (!check.legal) return point_to(other(server), PointReason::kFailedServe, check.reason);
    flight->bounce = 1;
    return std::nullopt;
  }

  // The first solvable of kServeDepths (a deep first bounce suits a deep second one, a short
  // one a short one; solve_serve fixes the depth, so the server tries them in order).
  std::optional<BallState> solve_any_serve(const physics::WorldFlightParams& flight,
                                           const Vec3& toss, const Vec2& second, const Vec3& spin,
                                           const ShotSolveParams& params) const {
    const double sign = toss.y() > 0.0 ? 1.0 : -1.0;
    for (const double depth : kServeDepths) {
      if (auto serve = solve_serve(flight, table_, toss, Vec2(toss.x(), sign * depth), second,
                                   spin, params)) {
        return serve;
      }
    }
    return std::nullopt;
  }

  std::optional<RallyEnd> opponent_serve(Flight* flight) {
    const OpponentProfile& profile = config_.opponent;
    ++strikes_;
    const double toss_height = opponent_rng_.uniform(kMinTossHeight, 0.40);
    const Vec3 toss(opponent_rng_.uniform(-0.4, 0.4), 1.6, 0.3);
    ShotSolveParams params;
    params.table_contact = truth_.table;
    for (int attempt = 0; attempt < kServeAttempts; ++attempt) {
      const ShotAim aim = choose_shot(profile, opponent_rng_, table_);
      if (!table_.on_table(aim.bounce_point.x(), aim.bounce_point.y())) {
        record(Line("serve_aim_off_table") << rally_ << aim.bounce_point);
        return point_to(Player::kRobot, PointReason::kFailedServe, "aimed off the table");
      }
      const auto serve = solve_any_serve(truth_.flight, toss, aim.bounce_point, aim.spin, params);
      if (!serve) continue;
      opponent_position_ = toss;
      record(Line("opponent_serve") << rally_ << *serve);
      flight->trajectory = physics::simulate(*serve, sim_);
      return judge(Player::kOpponent, toss_height, flight);
    }
    return point_to(Player::kRobot, PointReason::kFailedServe, "no serve solved");
  }

  RallyContext context() const {
    RallyContext c;
    c.opponent_position = opponent_position_;
    const auto points = referee_.points();
    c.robot_points = points.first;
    c.opponent_points = points.second;
    c.robot_games = referee_.games_won(Player::kRobot);
    c.opponent_games = referee_.games_won(Player::kOpponent);
    c.rally_index = rally_;
    c.strike_in_rally = robot_strikes_in_rally_;
    return c;
  }

  // The robot's serve: a ball it tosses kRobotTossHeight from behind its end line, struck so that
  // it bounces on the robot's half and then lands at the strategy's target (the planner's serve
  // mode: its cost uses the second landing). The strategy chooses with the toss at x = 0 in its
  // context; the robot then tosses in line with the target (|x| ≤ 0.6 m), since the racket can
  // turn the ball sideways only by friction. Planned on the robot's observation of its own toss
  // (sensor noise) from the serve book's strike for the target's cell (serve_book.hpp), executed
  // with actuator error in the true world.
  std::optional<RallyEnd> robot_serve(Flight* flight) {
    ++strikes_;
    RallyContext c = context();
    c.robot_serving = true;
    c.incoming = robot_toss(planner::Vec2::Zero(), model_.flight.g);
    ShotIntent intent = strategy_->choose(c, strategy_rng_);
    for (const auto& term : coach_objectives_) {
      if (intent.objectives.size() >= planner::kMaxObjectives) break;
      intent.objectives.push_back(term);
    }
    const BallState toss = robot_toss(intent.target, model_.flight.g);
    const BallState observed = world::observe(toss, config_.sensing.state, sensor_rng_);
    if (observer_) {
      // The ball the robot is about to strike: its own toss (t = 0 at the release).
      BallIncoming incoming;
      incoming.rally_index = rally_;
      incoming.strike_in_rally = robot_strikes_in_rally_;
      const physics::WorldFlight toss_flight(truth_.flight, toss);
      for (double t = 0.0; t <= kTossDisplayTime + 1e-12; t += kDisplayStep) {
        incoming.times.push_back(t);
        incoming.positions.push_back(toss_flight.state_at(t).position);
      }
      incoming.truth = toss;
      incoming.observed = observed;
      incoming.lead_time = 0.0;
      incoming.serve = true;
      observer_->on_ball_incoming(incoming);
    }
    planner::PlanRequest request = serve_request(model_, observed, intent.target, intent.objectives,
                                                 config_.planner, planner_rng_.next_u64());
    const double plan_begin = config_.clock ? config_.clock() : 0.0;
    // From the book's serve for the target's cell, refined on this toss and target, unless that
    // misses the target by more than local_tolerance (then the full search). A planner without a
    // refinement (the paper preset) gets nothing from the book and searches in full (measured in
    // docs/speed-2.md). The plan's time includes the book's plan of the cell when it plans it
    // now; its evaluations do not.
    if (auto warm = serve_book_->serve_for(intent.target, intent.objectives)) {
      request.warm_start = *warm;
      request.options.local_first = true;
    }
    const planner::StrikePlan plan = planner::plan_strike(model_, request);
    StrikePlanInfo info;
    info.rally_index = rally_;
    info.strike_in_rally = robot_strikes_in_rally_;
    info.serve = true;
    info.plan_time = config_.clock ? config_.clock() - plan_begin : 0.0;
    info.evaluations = plan.evaluations;
    record(Line("robot_serve") << rally_ << intent.target << toss.position << plan.feasible
                               << plan.reason << plan.strike[0] << plan.strike[1]
                               << plan.strike[2] << plan.strike[3]);
    if (observer_) observer_->on_strike_planned(plan, intent, info);
    if (!plan.feasible) {
      return point_to(Player::kOpponent, PointReason::kFailedServe,
                      "no serve found: " + plan.reason);
    }
    robot::Strike strike;
    strike.time = plan.strike[0];
    strike.position = plan.outcome.before.position;
    strike.velocity = planner::strike_velocity(plan.strike);
    strike.angles = planner::strike_angles(plan.strike);
    const robot::Strike executed = robot::apply(actuator_, actuator_rng_, strike);
    const world::ExecutedStrike e = world::execute_strike(truth_, toss, executed, table_);
    ++robot_strikes_in_rally_;  // the serve is the robot's first strike of the rally
    record(Line("robot_serve_executed") << rally_ << e.hit << world::to_string(e.miss)
                                        << e.contact_time << e.contact_point);
    if (!e.hit) {
      return point_to(Player::kOpponent, PointReason::kFailedServe,
                      std::string("missed its own toss: ") + world::to_string(e.miss));
    }
    flight->trajectory = e.flight;
    return judge(Player::kRobot, kRobotTossHeight, flight);
  }

  std::optional<RallyEnd> robot_turn(Flight* flight) {
    const TrajectoryEvent bounce = flight->trajectory.events[flight->bounce];
    const BallState truth_t0 = bounce.state;
    const double lead_time = bounce.time;
    const double plan_begin = config_.clock ? config_.clock() : 0.0;
    const RobotTurn turn =
        match::robot_turn(turn_config_, IncomingFlight{flight->trajectory, sim_, flight->bounce},
                          context(), *strategy_,
                          TurnStreams{sensor_rng_, strategy_rng_, actuator_rng_, planner_rng_});
    StrikePlanInfo info;
    info.rally_index = rally_;
    info.strike_in_rally = robot_strikes_in_rally_;
    info.plan_time = config_.clock ? config_.clock() - plan_begin : 0.0;
    info.evaluations = turn.evaluations;
    info.replanned = turn.replanned;
    info.sensing = turn.sensing;
    info.frames = turn.frames;
    info.plans = turn.plans;
    info.estimate_error = turn.error;
    Line seen("ball_incoming");
    seen << rally_ << robot_strikes_in_rally_ << truth_t0 << turn.observed << lead_time
         << turn.observed_bounce_time << to_string(turn.sensing) << turn.frames << turn.plans
         << turn.feasible;
    record(seen);
    if (observer_) {
      BallIncoming incoming;
      incoming.rally_index = rally_;
      incoming.strike_in_rally = robot_strikes_in_rally_;
      for (double t = 0.0; t < lead_time; t += kDisplayStep) incoming.times.push_back(t);
      incoming.times.push_back(lead_time);
      for (const auto& st : physics::sample(flight->trajectory, sim_, incoming.times)) {
        incoming.positions.push_back(st.position);
      }
      incoming.truth = truth_t0;
      incoming.observed = turn.observed;
      incoming.lead_time = lead_time;
      incoming.observed_bounce_time = turn.observed_bounce_time;
      incoming.frames = turn.frames_seen;
      incoming.track = turn.track;
      observer_->on_ball_incoming(incoming);
    }
    const ShotIntent& intent = turn.intent;
    const planner::StrikePlan& plan = turn.plan;
    record(Line("strike_planned") << rally_ << intent.target
                                  << static_cast<int>(intent.objectives.size()) << plan.feasible
                                  << plan.reason << plan.strike[0] << plan.strike[1]
                                  << plan.strike[2] << plan.strike[3]);
    if (observer_) observer_->on_strike_planned(plan, intent, info);
    if (!turn.feasible) {
      ++losses_.infeasible;
      return point_to(Player::kOpponent, PointReason::kNoFeasibleStrike, plan.reason);
    }
    if (turn.error) estimate_errors_.push_back(*turn.error);
    plans_.push_back(turn.plans);
    const world::ExecutedStrike& e = turn.result;
    ++strikes_;
    ++robot_strikes_;
    ++robot_strikes_in_rally_;
    if (e.landed) {
      landing_error_sum_ += turn.error_to_target;
      ++landed_;
      if (e.on_opponent_half) ++robot_returns_on_table_;
    }
    record(Line("strike_executed") << rally_ << e.hit << world::to_string(e.miss)
                                   << e.contact_time << e.contact_point << e.landed << e.hit_net
                                   << e.landing << e.on_opponent_half);
    if (observer_) {
      StrikeExecuted s;
      s.rally_index = rally_;
      s.strike_in_rally = robot_strikes_in_rally_ - 1;
      s.hit = e.hit;
      s.miss = e.miss;
      s.contact_time = e.contact_time;
      s.contact_point = e.contact_point;
      s.racket_angles = e.racket_angles;
      s.racket_normal = e.racket_normal;
      s.landed = e.landed;
      s.hit_net = e.hit_net;
      s.landing = e.landing;
      s.on_opponent_half = e.on_opponent_half;
      s.target = intent.target;
      if (e.hit) {
        const double end = e.flight.events.empty() ? e.flight.end_time : e.flight.events[0].time;
        for (double t = 0.0; t < end; t += kDisplayStep) s.times.push_back(t);
        s.times.push_back(end);
        for (const auto& b : physics::sample(e.flight, sim_, s.times)) {
          s.positions.push_back(b.position);
        }
      }
      observer_->on_strike_executed(s);
    }
    if (!e.hit) {
      ++losses_.missed;
      if (e.miss == world::Miss::kBouncedFirst) {
        return point_to(Player::kOpponent, PointReason::kDoubleBounce, "bounced before the racket");
      }
      return point_to(Player::kOpponent, PointReason::kRobotMiss, world::to_string(e.miss));
    }
    if (auto end = check_return(Player::kRobot, e.flight)) {
      if (end->reason == PointReason::kNet) ++losses_.net;
      else ++losses_.out;  // out, wrong_half
      return end;
    }
    flight->trajectory = e.flight;
    flight->bounce = 0;
    return std::nullopt;
  }

  std::optional<RallyEnd> opponent_turn(Flight* flight) {
    const OpponentProfile& profile = config_.opponent;
    const auto& events = flight->trajectory.events;
    const TrajectoryEvent& bounce = events[flight->bounce];
    const double next = flight->bounce + 1 < events.size() ? events[flight->bounce + 1].time
                                                           : flight->trajectory.end_time;
    const double meet =
        std::min(bounce.time + kOpponentMeetDelay, bounce.time + 0.5 * (next - bounce.time));
    const BallState at_meet = physics::sample(flight->trajectory, sim_, {meet}).front();
    const bool returns = decide_return(profile, bounce.state, opponent_rng_);
    record(Line("opponent_decides") << rally_ << returns << meet << at_meet);
    if (!returns) return point_to(Player::kRobot, PointReason::kOpponentMiss, "not returned");
    if (meet < profile.reaction) {
      return point_to(Player::kRobot, PointReason::kOpponentMiss, "too fast to react");
    }
    if (at_meet.position.y() <= 0.0 || at_meet.position.z() <= table_.floor_z + 0.05) {
      return point_to(Player::kRobot, PointReason::kOpponentMiss, "out of reach");
    }
    const ShotAim aim = choose_shot(profile, opponent_rng_, table_);
    // solve_shot needs z > 0: a ball met below the table's surface is lifted to just above it
    // (the opponent scoops it from beside the table).
    Vec3 hit = at_meet.position;
    hit.z() = std::max(hit.z(), 0.03);
    const auto shot = solve_shot(truth_.flight, table_, hit, aim);
    ++strikes_;
    record(Line("opponent_shot") << rally_ << aim.bounce_point << aim.speed << aim.spin
                                 << shot.has_value());
    if (!shot) return point_to(Player::kRobot, PointReason::kOpponentError, "no shot solved");
    opponent_position_ = hit;
    record(Line("opponent_ball") << rally_ << *shot);
    flight->trajectory = physics::simulate(*shot, sim_);
    flight->bounce = 0;
    return check_return(Player::kOpponent, flight->trajectory);
  }

  const MatchConfig& config_;
  const ShotChooser* strategy_;
  MatchObserver* observer_;
  std::vector<planner::Objective> coach_objectives_;  // the config's, or a RallyControl's
  Referee referee_;
  physics::TableParams table_;
  world::WorldCoefficients truth_;
  physics::SimulationParams sim_;
  planner::StrikeModel model_;
  std::shared_ptr<ServeBook> serve_book_;  // config_.serve_book, or the match's own
  robot::ActuatorErrorModel actuator_;  // config_.actuator with the robot's wrist errors
  RobotTurnConfig turn_config_;         // the robot's turn (coach_objectives kept up to date)
  Rng world_rng_, sensor_rng_, actuator_rng_, opponent_rng_, strategy_rng_, planner_rng_;
  Fnv1a hash_;

  int rally_ = 0;
  int strikes_ = 0;
  int robot_strikes_in_rally_ = 0;
  Vec3 opponent_position_ = Vec3::Zero();

  int robot_strikes_ = 0;
  int robot_returns_on_table_ = 0;
  int landed_ = 0;
  double landing_error_sum_ = 0.0;
  int robot_points_ = 0, opponent_points_ = 0;
  RobotLosses losses_;
  std::vector<EstimateError> estimate_errors_;
  std::vector<double> plans_;
};

}  // namespace

MatchSummary play_match(const MatchConfig& config, const ShotChooser& strategy,
                        MatchObserver* observer) {
  if (auto error = validate(config.rules)) throw std::invalid_argument(*error);
  MatchEngine engine(config, strategy, observer);
  return engine.run();
}

}  // namespace pingpong::match
