// Training drills (issue 6): what a coach programs on a training robot. A ball feeder at the
// opponent's end plays a sequence of balls, each with a placement, speed and spin and their
// spreads, an interval and a repeat count; the robot returns each with its strategy.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "engine/match/opponent.hpp"
#include "engine/match/robot_turn.hpp"

namespace pingpong::match {

// One programmed ball of a drill.
struct DrillBall {
  Vec2 placement = Vec2(0.0, -0.8);      // where it bounces on the robot's half [m]
  Vec2 placement_spread = Vec2(0.0, 0.0);  // standard deviation per axis [m]
  double speed = 6.0;                    // at that bounce [m/s]
  double speed_spread = 0.0;             // [m/s]
  SpinKind spin = SpinKind::kFlat;       // its axis, as in choose_shot
  double spin_amount = 10.0;             // magnitude [rad/s] (sidespin: + curves it towards +x)
  double spin_spread = 0.0;              // [rad/s]
  double interval = 1.5;                 // from this ball's feed to the next [s]
  int repeat = 1;                        // how many times in a row
};

struct Drill {
  std::string name = "drill";
  Vec3 feeder = Vec3(0.0, 1.6, 0.3);  // where the feeder releases the balls [m]
  std::vector<DrillBall> balls;       // played in order, each `repeat` times
};

struct DrillConfig {
  Drill drill;
  RobotTurnConfig robot;         // world, sensing, actuator noise, planner, coach objectives
  double world_variation = 0.03; // the session's coefficients vary by this (1 σ, relative)
  std::uint64_t seed = 1;
};

// One fed ball and what the robot did with it.
struct DrillRecord {
  int index = 0;           // over the session
  int ball = 0;            // which programmed ball
  int repetition = 0;      // its repeat number
  double time = 0.0;       // its feed time in the session [s] (the intervals summed)
  bool fed = false;        // the feeder's shot was solved and bounced on the robot's half
  ShotAim aim;             // the feeder's shot (placement and spread applied)
  bool feasible = false;   // the robot found a strike
  std::string reason;      // why not, when not
  bool hit = false;        // the racket met the ball
  bool returned = false;   // it landed on the opponent's half
  Vec2 target = Vec2::Zero();
  Vec2 racket_angles = Vec2::Zero();  // the played strike's face (ψ, θ) as planned [rad]
  bool landed = false;     // the hit ball came down (a net ball may not): landing and error set
  Vec2 landing = Vec2::Zero();
  double error = 0.0;      // landing − target when it landed [m]
  double plan_evaluations = 0.0;
  int frames = 0;          // camera frames behind the estimate it struck from
  int plans = 0;           // plans made for this ball
  std::optional<EstimateError> estimate_error;  // at the strike (a plan was committed)
};

inline constexpr int kMapColumns = 6;  // across the opponent's half (x)
inline constexpr int kMapRows = 4;     // along it (y), net to end line

struct DrillResult {
  std::vector<DrillRecord> records;
  int fed = 0, returned = 0;
  double return_rate = 0.0;    // returned / fed
  double mean_error = 0.0, median_error = 0.0, p90_error = 0.0;  // over the balls that landed [m]
  EstimateError median_estimate_error;  // over the balls with a committed plan
  // Landings on the opponent's half, counted per cell (row 0 at the net, column 0 at −x).
  std::array<std::array<int, kMapColumns>, kMapRows> landing_map{};
};

// A drill that cannot be played (no balls, a repeat < 1, a placement on the wrong half…):
// the first problem found, naming the field ("balls[2].repeat: must be ≥ 1"), or empty.
std::string validate(const Drill& drill);

// Plays the whole session. Deterministic by seed. Each ball is independent: the racket waits at
// rest at the ready pose before each feed (every interval ≥ 1 s gives it the time to get back).
DrillResult run_drill(const DrillConfig& config, const ShotChooser& strategy);

}  // namespace pingpong::match
