// The PSO allocates nothing once its scratch is warm (DESIGN: no heap allocation in hot loops).
// Its own executable, because it replaces the global operator new and delete with counting ones.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "tests/support/counting_new.hpp"

#include "engine/planner/pso.hpp"
#include "tests/engine/planner/test_functions.hpp"

namespace pingpong::planner {
namespace {

using Vec4 = Eigen::Vector4d;

using testing::rosenbrock;


TEST(PsoAllocation, CounterSeesAllocations) {
  // The pointers escape through a volatile, so the compiler may not elide the allocations.
  void* volatile sink = nullptr;
  const long before = allocations();
  sink = new int(1);
  delete static_cast<int*>(sink);
  sink = new std::max_align_t[3];
  delete[] static_cast<std::max_align_t*>(sink);
  struct alignas(64) Wide {
    double x[8];
  };
  sink = new Wide{};
  delete static_cast<Wide*>(sink);
  EXPECT_EQ(allocations() - before, 3);

  // The overload without a scratch makes one, so it must allocate: the counter catches it.
  const long before_run = allocations();
  pso_minimize<4>(rosenbrock, Vec4::Constant(-2.0), Vec4::Constant(2.0), PsoOptions{});
  EXPECT_GT(allocations() - before_run, 0);
}

TEST(PsoAllocation, WarmScratchMeansNoAllocationAtAll) {
  PsoOptions options;
  options.swarm = 30;
  options.iterations = 200;
  PsoScratch<4> scratch;
  const Vec4 lower = Vec4::Constant(-2.0);
  const Vec4 upper = Vec4::Constant(2.0);
  pso_minimize(rosenbrock, lower, upper, options, scratch);  // warm-up: sizes the scratch

  long before = allocations();
  PsoResult<4> result = pso_minimize(rosenbrock, lower, upper, options, scratch);
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_EQ(result.evaluations, 30 * 201);

  // A smaller swarm, another seed, and an observer: still nothing.
  options.swarm = 10;
  options.seed = 77;
  double last = 0.0;
  before = allocations();
  result = pso_minimize(rosenbrock, lower, upper, options, scratch,
                        [&last](int, double cost, const Vec4&) { last = cost; });
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_EQ(last, result.best_cost);
}

TEST(PsoAllocation, ScratchReservedUpFrontMeansNoAllocationOnTheFirstCall) {
  PsoScratch<4> scratch(10);
  const long before = allocations();
  const PsoResult<4> result =
      pso_minimize(rosenbrock, Vec4::Constant(-2.0), Vec4::Constant(2.0), PsoOptions{}, scratch);
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_EQ(result.evaluations, 10 * 21);
}

}  // namespace
}  // namespace pingpong::planner
