// check_strike (the PSO's inner loop) and plan_motion allocate nothing (DESIGN: no heap
// allocation in hot loops). Its own executable, because it replaces the global operator new and
// delete with counting ones.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "tests/support/counting_new.hpp"

#include "engine/core/random.hpp"
#include "engine/robot/motion.hpp"

namespace pingpong::robot {
namespace {


TEST(RobotAllocation, CounterSeesAllocations) {
  void* volatile sink = nullptr;
  const long before = allocations();
  sink = new int(1);
  delete static_cast<int*>(sink);
  EXPECT_EQ(allocations() - before, 1);
  // Sampling a motion builds vectors: the counter catches it.
  const RobotModel model;
  const MotionPlan plan = plan_motion(model, RacketState{model.ready, Vec3::Zero()}, 0.1, 0.4,
                                      Vec3(0.3, -0.9, 0.3), Vec3(0.5, 2.0, 1.0));
  ASSERT_TRUE(plan.feasibility.feasible);
  const long before_sampling = allocations();
  const MotionSamples s = sample_motion(plan.motion);
  EXPECT_GT(allocations() - before_sampling, 0);
  EXPECT_GT(s.times.size(), 0u);
}

TEST(RobotAllocation, CheckStrikeAndPlanMotionAllocateNothing) {
  const RobotModel model;
  Rng rng(5);
  int feasible = 0;
  const long before = allocations();
  for (int i = 0; i < 5000; ++i) {
    RacketState now;
    Vec3 position, velocity;
    for (int k = 0; k < 3; ++k) {
      now.position[k] = rng.uniform(model.workspace.lower[k], model.workspace.upper[k]);
      now.velocity[k] = rng.uniform(-3.0, 3.0);
      position[k] = rng.uniform(model.workspace.lower[k], model.workspace.upper[k]);
      velocity[k] = rng.uniform(-4.0, 4.0);
    }
    const double T = rng.uniform(0.05, 0.9);
    const Feasibility f = check_strike(model, now, 0.05, T, position, velocity);
    const MotionPlan plan = plan_motion(model, now, 0.05, T, position, velocity);
    feasible += f.feasible && plan.feasibility.feasible;
  }
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_GT(feasible, 100);
}

}  // namespace
}  // namespace pingpong::robot
