// One robot turn in the world (issues 5, 6 and 16), the only one: matches and drills both play
// the robot's turn through robot_turn() and only record what it reports.
//
// The robot senses the incoming ball in one of two ways (SensingConfig::mode):
// - camera (the default, MODEL §9): frames of the ball's centre from the moment it leaves the
//   sender's racket, each usable a latency after it was taken; a ball filter on the world's model
//   at nominal coefficients (perception/ball_filter.hpp) turns them into an estimate with its
//   covariance. The robot plans from its first usable estimate that predicts a bounce on its half
//   (the strategy chooses the intent then, once), and replans as frames arrive while the strike
//   is more than `commit_time` ahead, each plan warm-started from the last and its motion re-timed
//   from the racket's moving state (rule 5); then it swings the last plan.
// - state (the comparison): the ball's full state (position, velocity, spin) read directly with
//   normal noise, twice: just after the sender's strike (predict the bounce, choose, plan, start
//   moving) and just after the real bounce (replan from the racket's state on the first motion:
//   a correction of the first strike, the full search only when it finds nothing feasible).
//
// The robot's clock is the flight's: t = 0 when the ball leaves the sender's racket (frames are
// stamped so). A plan's t = 0 is the ball state it planned from: just after the (estimated)
// bounce, or, once the filter has seen the bounce, the estimate at the moment it plans.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/match/intent.hpp"
#include "engine/perception/ball_filter.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/planner/strike_planner.hpp"
#include "engine/robot/actuator.hpp"
#include "engine/world/camera.hpp"
#include "engine/world/world.hpp"

namespace pingpong::match {

enum class Sensing { kCamera, kState };
// "camera", "state".
const char* to_string(Sensing sensing);
bool parse_sensing(std::string_view name, Sensing* out);

struct SensingConfig {
  Sensing mode = Sensing::kCamera;
  world::CameraParams camera;                      // mode camera: rate, σ, latency
  // The filter's prediction (perception/ball_filter.hpp; unscented by measurement there).
  perception::FilterKind filter = perception::FilterKind::kUnscented;
  world::SensorNoise state{0.002, 0.05, 5.0};      // mode state: [m], [m/s], [rad/s]
  double commit_time = 0.030;  // no replan later than this before the strike [s]
  // Camera mode: at every frame the robot checks its current plan against the new estimate (the
  // nominal world's ball at the strike time, and where that strike then lands) and replans when
  // the meeting point moved by more than `replan_distance` or the landing by more than
  // `replan_landing` since the plan was made, or the plan no longer lands. A plan that fits
  // keeps its motion: replanning every frame regardless changes nothing the robot would notice
  // but costs a plan a frame.
  double replan_distance = 0.002;  // [m]
  double replan_landing = 0.01;    // [m]
  int max_plans = 50;              // plans per strike, at most
  // Without a plan in force, a plan that found nothing feasible is tried again this many frames
  // later (the estimate changes little from one frame to the next; a ball out of reach stays
  // out of reach).
  int retry_frames = 4;
  // Widen the planner's sensitivity σ (the robustness term's actuator errors) by the estimate's
  // own uncertainty: the position's deviation along the ball's path as a timing error, the
  // velocity's per axis as a racket velocity error. Measured in docs/benchmarks.md ("The
  // robot's eyes"): it does not pay at the default camera, so it is off.
  bool widen_sensitivity = false;
  // The first plan sets the racket moving, so it waits for an estimate worth moving on: the
  // predicted position just after the bounce known to `first_plan_sd` (the largest axis' standard
  // deviation) — unless the bounce is less than `first_plan_deadline` ahead, when the robot
  // plans on what it has. A frame after one whose deviation was over twice `first_plan_sd`
  // waits without forecasting (robot_turn.cpp).
  double first_plan_sd = 0.01;         // [m]
  double first_plan_deadline = 0.15;   // [s]
};

// The limits validate() enforces (a camera outside them is refused, not clamped).
inline constexpr double kMaxCameraRate = 1000.0;    // [Hz]
inline constexpr double kMaxCameraSigma = 0.05;     // [m]
inline constexpr double kMaxCameraLatency = 0.2;    // [s]: the shortest flight to the robot is
                                                    // about 0.3 s; a later frame is useless
// The first problem with `sensing`, naming the field as the interfaces spell it ("camera.hz:
// must be > 0 (frames per second)"), or empty.
std::string validate(const SensingConfig& sensing);

struct RobotTurnConfig {
  world::WorldCoefficients truth;      // the world's real coefficients (the robot never reads them)
  SensingConfig sensing;
  robot::ActuatorErrorModel actuator;  // on the executed strike (the wrist's errors added here)
  planner::StrikeModel model;          // what the robot believes
  planner::PlannerOptions planner = planner::preset_options(planner::Preset::kDefault);
  std::vector<planner::Objective> coach_objectives;  // layered on the strategy's terms (cap 16)
  // A monotonic clock in seconds (the engine reads none itself): when set, each plan's wall time
  // is measured into PlanStep::wall_time. It never changes what is played.
  std::function<double()> clock;
};

// The generators a turn draws from (the caller owns them): sensing (3 normals a camera frame
// taken, or 18 for the two state observations), the strategy's choice, the actuator's error
// (7 normals when a strike is executed, 9 with a wrist), and the planner's seed (one draw).
struct TurnStreams {
  Rng& sensor;
  Rng& strategy;
  Rng& actuator;
  Rng& planner;
};

// The incoming ball, as the world flies it.
struct IncomingFlight {
  const physics::Trajectory& trajectory;  // true, from the sender's strike (t = 0)
  const physics::SimulationParams& sim;   // the truth it was flown in (to sample it)
  std::size_t bounce = 0;                 // the index of its bounce on the robot's half
};

// The robot's estimate error at the strike: the state it struck from, flown in the nominal world
// to the strike's time, against the true ball then (norms).
struct EstimateError {
  double position = 0.0;  // [m]
  double velocity = 0.0;  // [m/s]
  double spin = 0.0;      // [rad/s]
};

// The q-quantile of `values` (nearest rank; 0 when empty), and the per-component medians of
// estimate errors (zeros when empty).
double quantile(std::vector<double> values, double q);
EstimateError median_error(const std::vector<EstimateError>& errors);

// The filter's estimate after a frame: for a viewer (the estimated path and its uncertainty).
struct TrackPoint {
  double time = 0.0;                      // the frame's time [s]
  physics::Vec3 position = physics::Vec3::Zero();
  physics::Vec3 sd = physics::Vec3::Zero();  // per-axis standard deviation of the position [m]
};

// One plan the robot made (for tests and benchmarks: what it knew and where the racket was).
struct PlanStep {
  double time = 0.0;            // when it planned [s, flight clock]: the motion's t = 0
  double origin = 0.0;          // the plan's t = 0 [s, flight clock]
  int frames = 0;               // frames behind its estimate (0 in state mode)
  robot::RacketState racket;    // the racket's state it planned from
  bool feasible = false;
  std::optional<robot::Motion> motion;  // when feasible
  bool adopted = false;         // it became the plan in force (a feasible plan the robot believes
                                // lands farther from the target than the one in force is not)
  long evaluations = 0;
  double wall_time = 0.0;       // [s] with RobotTurnConfig::clock, else 0
};

struct RobotTurn {
  Sensing sensing = Sensing::kCamera;
  ShotIntent intent;               // what the strategy asked for (coach terms included)
  bool chose = false;              // the robot had an estimate to choose from
  // The plan played, or when none was feasible the last one tried (reason says why).
  planner::StrikePlan plan;
  bool feasible = false;           // a feasible plan was committed
  robot::Strike strike;            // the committed strike, time after the real bounce
  // What the robot knew: its estimate just after the bounce (the estimated one), and when.
  physics::BallState observed;
  double observed_bounce_time = 0.0;  // [s]
  // Camera mode: the estimate its swing was last checked against before it committed (the swing
  // is kept while that estimate says it still lands where planned), its error at the strike, and
  // the frames behind it. State mode: the observation it planned from; no frames.
  std::optional<EstimateError> error;  // when a plan was committed
  int frames = 0;
  int plans = 0;                   // plans made for this strike
  bool replanned = false;          // the plan played is not the first feasible one
  std::vector<PlanStep> history;   // every plan made, in order
  long evaluations = 0;            // cost evaluations over all of them
  std::vector<world::Frame> frames_seen;  // camera mode: the frames it used, in order
  std::vector<TrackPoint> track;           // camera mode: the estimate after each of them
  // The strike in the world.
  bool executed = false;
  world::ExecutedStrike result;
  bool returned = false;           // the struck ball landed on the opponent's half
  double error_to_target = 0.0;    // landing distance from the intent's target, when it landed
};

// Plays the robot's turn. `context` is the rally's; its `incoming` is set to the robot's
// predicted post-bounce state before the strategy sees it.
RobotTurn robot_turn(const RobotTurnConfig& config, const IncomingFlight& incoming,
                     const RallyContext& context, const ShotChooser& strategy,
                     const TurnStreams& streams);

}  // namespace pingpong::match
