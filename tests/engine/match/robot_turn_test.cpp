// The one robot turn (issue 16): camera frames → filter → plans → commit → swing, and the direct
// state sensing kept for comparison. What the robot knew, and that no replan asks the robot for a
// motion it cannot make.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "engine/match/opponent.hpp"
#include "engine/match/robot_turn.hpp"
#include "engine/robot/motion.hpp"

namespace pingpong::match {
namespace {

using physics::Vec3;
using planner::Vec2;

class FixedTarget : public ShotChooser {
 public:
  explicit FixedTarget(Vec2 target) : target_(target) {}
  ShotIntent choose(const RallyContext&, Rng&) const override {
    ShotIntent intent;
    intent.target = target_;
    return intent;
  }

 private:
  Vec2 target_;
};

// A ball from the opponent's stance to the robot's half, flown in the (unvaried) world.
struct Ball {
  physics::SimulationParams sim;
  physics::Trajectory trajectory;
};

Ball incoming_ball(const ShotAim& aim) {
  Ball b;
  b.sim.model = physics::FlightModelKind::kWorld;
  b.sim.duration = 3.0;
  const auto shot = solve_shot(physics::WorldFlightParams{}, physics::TableParams{},
                               Vec3(0.1, 1.6, 0.3), aim);
  EXPECT_TRUE(shot.has_value());
  b.trajectory = physics::simulate(*shot, b.sim);
  return b;
}

RobotTurnConfig turn_config(Sensing mode, const robot::RobotModel& robot = robot::wrist_robot()) {
  RobotTurnConfig c;
  c.sensing.mode = mode;
  c.model = planner::with_robot(c.model, robot);
  c.planner = planner::preset_options(planner::Preset::kDefault);
  c.planner.compensate = true;
  c.actuator = robot::ActuatorErrorModel{};  // no actuator error: the sensing alone
  return c;
}

struct Streams {
  explicit Streams(std::uint64_t seed)
      : sensor(seed), strategy(seed + 1), actuator(seed + 2), planner(seed + 3) {}
  Rng sensor, strategy, actuator, planner;
  TurnStreams get() { return TurnStreams{sensor, strategy, actuator, planner}; }
};

RobotTurn play(const RobotTurnConfig& config, const Ball& ball, std::uint64_t seed,
               Vec2 target = Vec2(0.3, 0.9)) {
  const FixedTarget strategy(target);
  Streams streams(seed);
  return robot_turn(config, IncomingFlight{ball.trajectory, ball.sim, 0}, RallyContext{},
                    strategy, streams.get());
}

const ShotAim kTopspinDrive{Vec2(0.2, -0.9), 6.0, Vec3(40.0, 0.0, 0.0)};

TEST(RobotTurn, TheCameraRobotTracksPlansAndReturnsTheBall) {
  const Ball ball = incoming_ball(kTopspinDrive);
  const RobotTurn turn = play(turn_config(Sensing::kCamera), ball, 7);
  ASSERT_TRUE(turn.feasible) << turn.plan.reason;
  EXPECT_EQ(turn.sensing, Sensing::kCamera);
  EXPECT_GT(turn.frames, 20);  // the frames behind the committed estimate
  EXPECT_GE(turn.plans, 1);
  EXPECT_EQ(static_cast<int>(turn.history.size()), turn.plans);
  EXPECT_EQ(turn.frames_seen.size(), turn.track.size() + 4);  // the filter is ready at frame 5
  // It estimated the bounce to within a couple of milliseconds, from positions alone.
  const double bounce_time = ball.trajectory.events[0].time;
  EXPECT_NEAR(turn.observed_bounce_time, bounce_time, 3e-3);
  ASSERT_TRUE(turn.error.has_value());
  EXPECT_LT(turn.error->position, 0.01);
  EXPECT_LT(turn.error->velocity, 0.15);
  EXPECT_TRUE(turn.executed);
  EXPECT_TRUE(turn.result.hit) << world::to_string(turn.result.miss);
  EXPECT_TRUE(turn.returned);
  EXPECT_LT(turn.error_to_target, 0.1);
  // Every frame it used was available before it committed, i.e. ≥ commit_time before the swing.
  const double strike_at = bounce_time + turn.strike.time;
  for (const auto& f : turn.frames_seen) {
    EXPECT_LE(f.time_available, strike_at - 0.03 + 1e-9);
  }
}

// Rule 5 through replanning: each plan starts from the racket's state on the motion then in
// force (or at rest at the ready pose before the first), and each motion is within the robot's
// limits by the independent check.
TEST(RobotTurn, ReplanningNeverAsksForAMotionTheRobotCannotMake) {
  int replans = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    RobotTurnConfig config = turn_config(Sensing::kCamera);
    config.sensing.camera.sigma = 0.004;  // noisier frames: more replans
    const double k = static_cast<double>(seed);
    const ShotAim aim{Vec2(-0.3 + 0.05 * k, -0.85), 5.0 + 0.2 * k,
                      Vec3(seed % 2 ? 30.0 : -20.0, 0.0, seed % 3 ? 0.0 : 25.0)};
    const Ball ball = incoming_ball(aim);
    const RobotTurn turn = play(config, ball, seed);
    const PlanStep* in_force = nullptr;
    for (const PlanStep& step : turn.history) {
      if (in_force == nullptr) {
        EXPECT_EQ(step.racket.position, config.model.robot.ready);
        EXPECT_EQ(step.racket.velocity, Vec3::Zero());
      } else {
        Vec3 p, v;
        Vec2 angles, rates;
        in_force->motion->state_at(step.time - in_force->time, &p, &v, nullptr);
        in_force->motion->angles_at(step.time - in_force->time, &angles, &rates);
        EXPECT_LT((step.racket.position - p).norm(), 1e-12);
        EXPECT_LT((step.racket.velocity - v).norm(), 1e-12);
        EXPECT_LT((step.racket.angles - angles).norm(), 1e-12);
        EXPECT_EQ(rates, Vec2::Zero()) << "the wrist replans at rest only";
        ++replans;
      }
      if (!step.feasible) {
        EXPECT_FALSE(step.adopted);
        continue;
      }
      ASSERT_TRUE(step.motion.has_value());
      const robot::Feasibility f = robot::check_motion(config.model.robot, *step.motion, 1e-6);
      EXPECT_TRUE(f.feasible) << "seed " << seed << " plan at " << step.time;
      Vec3 p0, v0;
      step.motion->state_at(0.0, &p0, &v0, nullptr);
      EXPECT_LT((p0 - step.racket.position).norm(), 1e-9);
      EXPECT_LT((v0 - step.racket.velocity).norm(), 1e-9);
      if (step.adopted) in_force = &step;
    }
  }
  EXPECT_GT(replans, 0) << "the suite must exercise replanning from a moving racket";
}

TEST(RobotTurn, TheSameSeedGivesTheSameTurn) {
  const Ball ball = incoming_ball(kTopspinDrive);
  const RobotTurnConfig config = turn_config(Sensing::kCamera);
  const RobotTurn a = play(config, ball, 11), b = play(config, ball, 11), c = play(config, ball, 12);
  EXPECT_EQ(a.plans, b.plans);
  EXPECT_EQ(a.plan.strike, b.plan.strike);
  EXPECT_EQ(a.result.landing, b.result.landing);
  EXPECT_EQ(a.observed.velocity, b.observed.velocity);
  EXPECT_NE(a.observed.velocity, c.observed.velocity);  // other frames
}

// The option that widens the robustness term's σ by the estimate's uncertainty reaches the
// planner (it changes the strikes chosen) and still returns the ball.
TEST(RobotTurn, WideningTheSensitivityByTheEstimateChangesThePlans) {
  const Ball ball = incoming_ball(kTopspinDrive);
  RobotTurnConfig config = turn_config(Sensing::kCamera);
  config.planner.robustness = 1.0;
  const RobotTurn plain = play(config, ball, 9);
  config.sensing.widen_sensitivity = true;
  const RobotTurn widened = play(config, ball, 9);
  ASSERT_TRUE(plain.feasible && widened.feasible);
  EXPECT_NE(plain.plan.strike, widened.plan.strike);
  EXPECT_TRUE(widened.returned);
}

// The estimate really comes from the frames: five times the camera's σ, several times the error.
TEST(RobotTurn, NoisierFramesGiveAWorseEstimate) {
  std::vector<double> fine, coarse;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Ball ball = incoming_ball(kTopspinDrive);
    RobotTurnConfig config = turn_config(Sensing::kCamera);
    const RobotTurn a = play(config, ball, seed);
    config.sensing.camera.sigma = 0.01;
    const RobotTurn b = play(config, ball, seed);
    if (a.error) fine.push_back(a.error->velocity);
    if (b.error) coarse.push_back(b.error->velocity);
  }
  ASSERT_GE(fine.size(), 8u);
  ASSERT_GE(coarse.size(), 5u);
  EXPECT_GT(quantile(coarse, 0.5), 2.0 * quantile(fine, 0.5));
}

TEST(RobotTurn, StateSensingObservesTwiceAndReplansFromTheMovingRacket) {
  const Ball ball = incoming_ball(kTopspinDrive);
  RobotTurnConfig config = turn_config(Sensing::kState);
  config.sensing.state = world::SensorNoise{};  // noiseless: the prediction is the truth
  const RobotTurn turn = play(config, ball, 3);
  ASSERT_EQ(turn.history.size(), 2u);
  ASSERT_TRUE(turn.history[0].feasible);
  const double bounce_time = ball.trajectory.events[0].time;
  EXPECT_NEAR(turn.history[0].origin, bounce_time, 1e-5);
  Vec3 p, v;
  turn.history[0].motion->state_at(bounce_time, &p, &v, nullptr);
  EXPECT_EQ(turn.history[1].racket.position, p);
  EXPECT_GT(turn.history[1].racket.velocity.norm(), 0.0) << "moving when the ball bounces";
  ASSERT_TRUE(turn.feasible);
  EXPECT_TRUE(turn.replanned);
  EXPECT_EQ(turn.frames, 0);
  EXPECT_TRUE(turn.frames_seen.empty());
  ASSERT_TRUE(turn.error.has_value());
  EXPECT_LT(turn.error->velocity, 1e-3);  // noiseless
  EXPECT_TRUE(turn.result.hit);
  EXPECT_TRUE(turn.returned);
}

// The state mode strikes only on a plan the robot can make: feasible and with its motion, as the
// camera mode. The paper's robot with compensation sometimes gets a strike the planner finds
// feasible whose motion cannot be planned at the world's meeting point; before this check the
// turn struck it anyway (a swing the robot cannot make).
TEST(RobotTurn, StateSensingStrikesOnlyOnAMotionTheRobotCanMake) {
  int strikes = 0, refused = 0;
  for (std::uint64_t seed = 1; seed <= 120; ++seed) {
    RobotTurnConfig config = turn_config(Sensing::kState, robot::paper_robot());
    config.planner = planner::preset_options(planner::Preset::kPaper);
    config.planner.compensate = true;
    config.planner.robustness = 1.0;
    const double k = static_cast<double>(seed % 10);
    const ShotAim aim{Vec2(-0.3 + 0.06 * k, -0.7 - 0.03 * static_cast<double>(seed % 5)),
                      5.0 + 0.2 * static_cast<double>(seed % 6),
                      Vec3(seed % 2 ? 30.0 : -20.0, 0.0, seed % 3 ? 0.0 : 25.0)};
    const Ball ball = incoming_ball(aim);
    // Targets over the whole half, as the random strategy's: most out of the paper robot's reach.
    const Vec2 target(-0.7 + 0.1 * static_cast<double>(seed % 15),
                      0.15 + 0.1 * static_cast<double>(seed % 12));
    const RobotTurn turn = play(config, ball, seed, target);
    for (const PlanStep& step : turn.history) {
      if (step.adopted) {
        EXPECT_TRUE(step.feasible) << "seed " << seed;
      }
    }
    if (!turn.feasible) {
      EXPECT_FALSE(turn.plan.feasible) << "seed " << seed << ": a feasible plan not struck";
      EXPECT_FALSE(turn.plan.reason.empty()) << "seed " << seed;
      if (turn.plan.reason.find("motion") != std::string::npos) ++refused;
      continue;
    }
    ++strikes;
    ASSERT_TRUE(turn.plan.motion.has_value()) << "seed " << seed;
    EXPECT_TRUE(robot::check_motion(config.model.robot, *turn.plan.motion, 1e-6).feasible)
        << "seed " << seed;
  }
  EXPECT_GT(strikes, 10);
  std::printf("state strikes %d, refused for their motion %d\n", strikes, refused);
}

TEST(RobotTurn, BadCameraSettingsAreRefusedNamingTheField) {
  SensingConfig s;
  EXPECT_EQ(validate(s), "");
  auto field = [](SensingConfig c) {
    const std::string m = validate(c);
    return m.substr(0, m.find(':'));
  };
  SensingConfig c = s;
  c.camera.rate = 0.0;
  EXPECT_EQ(field(c), "camera.hz");
  c.camera.rate = std::nan("");
  EXPECT_EQ(field(c), "camera.hz");
  c = s;
  c.camera.sigma = -0.001;
  EXPECT_EQ(field(c), "camera.sigma");
  c = s;
  c.camera.latency = 1.0;  // longer than any flight to the robot
  EXPECT_EQ(field(c), "camera.latency");
  c = s;
  c.commit_time = -1.0;
  EXPECT_EQ(field(c), "commit_time");
  Sensing mode;
  EXPECT_TRUE(parse_sensing("camera", &mode));
  EXPECT_EQ(mode, Sensing::kCamera);
  EXPECT_TRUE(parse_sensing("state", &mode));
  EXPECT_EQ(mode, Sensing::kState);
  EXPECT_FALSE(parse_sensing("eyes", &mode));
}

// A camera whose frames come too late to act on: the robot has nothing to plan from in time and
// says so, rather than striking blind.
TEST(RobotTurn, WithoutUsableFramesTheRobotDoesNotStrike) {
  const Ball ball = incoming_ball(kTopspinDrive);
  RobotTurnConfig config = turn_config(Sensing::kCamera);
  config.sensing.camera.rate = 2.0;  // two frames a second: never five before the strike
  const RobotTurn turn = play(config, ball, 5);
  EXPECT_FALSE(turn.feasible);
  EXPECT_FALSE(turn.executed);
  EXPECT_FALSE(turn.plan.reason.empty());
}

}  // namespace
}  // namespace pingpong::match
