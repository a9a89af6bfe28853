// Tests of the cameras (engine/world/camera.hpp, MODEL §9): frames at the rate from t = 0, their
// error's sample statistics against σ, the latency, a fixed number of draws per frame, the end of
// a dead ball, and determinism by seed.
#include "engine/world/camera.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace pingpong::world {
namespace {

// A slow ball from the opponent's side (it bounces on their half first, and flies on for 0.6 s).
BallState drive() {
  BallState s;
  s.position = Vec3(0.1, 1.7, 0.3);
  s.velocity = Vec3(-0.3, -4.5, 1.2);
  s.spin = Vec3(60.0, 0.0, 10.0);
  return s;
}

TEST(Camera, FramesAtTheRateFromTheRacketWithTheLatency) {
  Rng rng(1);
  const CameraParams camera;  // 200 Hz, 2 mm, 10 ms
  const auto frames =
      take_frames(WorldCoefficients{}, drive(), physics::TableParams{}, 0.5, camera, rng);
  ASSERT_FALSE(physics::simulate(drive(), world_simulation({}, {}, 0.6)).ended_early);
  ASSERT_EQ(frames.size(), 101u);  // 0, 5 ms, …, 500 ms
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_DOUBLE_EQ(frames[k].time_taken, static_cast<double>(k) / 200.0);
    EXPECT_DOUBLE_EQ(frames[k].time_available, frames[k].time_taken + 0.010);
  }
  // The first frame is the ball leaving the racket, give or take its error.
  EXPECT_LT((frames.front().position - drive().position).norm(), 5 * 0.002 * std::sqrt(3.0));
}

TEST(Camera, ErrorIsZeroMeanWithSigmaPerAxis) {
  Rng rng(2);
  const CameraParams camera;
  const physics::SimulationParams sim =
      world_simulation(WorldCoefficients{}, physics::TableParams{}, 1.0);
  const physics::Trajectory trajectory = physics::simulate(drive(), sim);
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
  long n = 0;
  std::vector<double> times;
  for (int flight = 0; flight < 60; ++flight) {
    const auto frames = take_frames(trajectory, sim, 0.6, camera, rng);
    if (times.empty()) {
      for (const auto& f : frames) times.push_back(f.time_taken);
    }
    const auto truth = physics::sample(trajectory, sim, times);
    ASSERT_EQ(frames.size(), truth.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const Vec3 e = frames[k].position - truth[k].position;
      sum += e;
      sum2 += e.cwiseProduct(e);
      ++n;
    }
  }
  ASSERT_GT(n, 7000);
  const double count = static_cast<double>(n);
  for (int axis = 0; axis < 3; ++axis) {
    const double mean = sum[axis] / count;
    const double sd = std::sqrt(sum2[axis] / count - mean * mean);
    EXPECT_LT(std::abs(mean), 4.0 * camera.sigma / std::sqrt(count)) << "axis " << axis;
    // The sample sd of n normals has a relative sd of 1/√(2n) ≈ 0.8 %: 4 % is five of them.
    EXPECT_NEAR(sd, camera.sigma, 0.04 * camera.sigma) << "axis " << axis;
  }
}

TEST(Camera, ThreeDrawsPerFrameWhateverSigma) {
  const physics::SimulationParams sim =
      world_simulation(WorldCoefficients{}, physics::TableParams{}, 1.0);
  const physics::Trajectory trajectory = physics::simulate(drive(), sim);
  Rng exact(3), noisy(3), reference(3);
  const auto perfect = take_frames(trajectory, sim, 0.3, {200.0, 0.0, 0.01}, exact);
  const auto frames = take_frames(trajectory, sim, 0.3, {200.0, 0.005, 0.01}, noisy);
  for (std::size_t k = 0; k < 3 * perfect.size(); ++k) reference.normal();
  // The generators continue identically: the draws never depended on the values.
  const std::uint64_t next = reference.next_u64();
  EXPECT_EQ(exact.next_u64(), next);
  EXPECT_EQ(noisy.next_u64(), next);
  // σ = 0: the truth itself.
  std::vector<double> times;
  for (const auto& f : perfect) times.push_back(f.time_taken);
  const auto truth = physics::sample(trajectory, sim, times);
  for (std::size_t k = 0; k < perfect.size(); ++k) {
    EXPECT_EQ(perfect[k].position, truth[k].position);
    EXPECT_NE(frames[k].position, truth[k].position);
  }
}

TEST(Camera, SameSeedSameFrames) {
  Rng a(4), b(4), c(5);
  const auto fa = take_frames(WorldCoefficients{}, drive(), physics::TableParams{}, 0.4, {}, a);
  const auto fb = take_frames(WorldCoefficients{}, drive(), physics::TableParams{}, 0.4, {}, b);
  const auto fc = take_frames(WorldCoefficients{}, drive(), physics::TableParams{}, 0.4, {}, c);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t k = 0; k < fa.size(); ++k) EXPECT_EQ(fa[k].position, fb[k].position);
  EXPECT_NE(fa[5].position, fc[5].position);
}

TEST(Camera, NoFramesOfADeadBallOrAtNoRate) {
  Rng rng(6);
  BallState into_net = drive();
  into_net.velocity = Vec3(0.0, -6.0, -1.0);  // flies into the net
  const physics::SimulationParams sim =
      world_simulation(WorldCoefficients{}, physics::TableParams{}, 2.0);
  const physics::Trajectory trajectory = physics::simulate(into_net, sim);
  ASSERT_TRUE(trajectory.ended_early);
  const auto frames = take_frames(trajectory, sim, 2.0, {}, rng);
  ASSERT_FALSE(frames.empty());
  EXPECT_LE(frames.back().time_taken, trajectory.end_time);
  EXPECT_LT(frames.size(), 2.0 * 200.0);
  EXPECT_TRUE(take_frames(trajectory, sim, 1.0, {0.0, 0.002, 0.01}, rng).empty());
}

}  // namespace
}  // namespace pingpong::world
