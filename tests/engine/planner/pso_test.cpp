// Tests of the deterministic Rng (engine/core/random.hpp) and the generic PSO
// (engine/planner/pso.hpp, MODEL §7).
#include "engine/planner/pso.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/random.hpp"
#include "tests/engine/planner/test_functions.hpp"
#include "tests/support/bitwise.hpp"

namespace pingpong::planner {
namespace {

using Vec1 = Eigen::Matrix<double, 1, 1>;
using Vec4 = Eigen::Vector4d;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using pingpong::testing::bits;
using pingpong::testing::bitwise_equal;

using testing::rosenbrock;

// Every point the optimiser asked about, with the cost it was given.
struct Evaluation {
  Vec4 point;
  double cost;
};

// Wraps a cost and records every evaluation.
template <class F>
auto recording(F f, std::vector<Evaluation>& log) {
  return [f, &log](const Vec4& p) {
    const double c = f(p);
    log.push_back({p, c});
    return c;
  };
}

// ---------------------------------------------------------------------------------------------
// Rng

TEST(Rng, SplitMix64MatchesReference) {
  std::uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xE220A8397B1DCDAFULL);  // Vigna's splitmix64.c, seed 0
}

TEST(Rng, Xoshiro256StarStarMatchesReference) {
  // xoshiro256** 1.0 from state {1, 2, 3, 4}: the reference implementation's first outputs.
  Rng rng = Rng::from_state({1, 2, 3, 4});
  EXPECT_EQ(rng.next_u64(), 11520ULL);
  EXPECT_EQ(rng.next_u64(), 0ULL);
  EXPECT_EQ(rng.next_u64(), 1509978240ULL);
  EXPECT_EQ(rng.next_u64(), 1215971899390074240ULL);
}

TEST(Rng, SeedGivesAFixedSequenceBitForBit) {
  // Golden values, checked against an independent port of the same algorithms in Python
  // (whose floats are IEEE doubles with correctly rounded +, −, ×, ÷, sqrt). A change here
  // changes every seeded plan and match replay.
  Rng rng(42);
  EXPECT_EQ(rng.next_u64(), 1546998764402558742ULL);
  EXPECT_EQ(rng.next_u64(), 6990951692964543102ULL);
  EXPECT_EQ(rng.next_u64(), 12544586762248559009ULL);
  EXPECT_EQ(bits(rng.uniform01()), bits(0x1.d9715a8e0766cp-1));
  EXPECT_EQ(bits(rng.uniform01()), bits(0x1.fbcdb8ffc5d8bp-1));
  EXPECT_EQ(bits(rng.uniform01()), bits(0x1.8a1b4a6202f2ap-1));
  EXPECT_EQ(bits(rng.normal()), bits(0x1.db514bfac5b4ep-2));
  EXPECT_EQ(bits(rng.normal()), bits(0x1.7b6195d5a3e23p-1));
  EXPECT_EQ(bits(rng.normal()), bits(0x1.79eb7c13cfccdp+0));
  EXPECT_EQ(bits(rng.normal()), bits(0x1.e20eadc1acf5bp-2));
  EXPECT_EQ(bits(rng.normal()), bits(0x1.02007c2380aeap+0));
}

TEST(Rng, DefaultSeedIsOneAndCopiesContinueTheSequence) {
  Rng a;
  Rng b(1);
  EXPECT_EQ(a.next_u64(), b.next_u64());
  a.normal();  // leaves a spare behind, which the copy must carry
  Rng c = a;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(bits(a.normal()), bits(c.normal()));
  EXPECT_NE(Rng(1).next_u64(), Rng(2).next_u64());
}

TEST(Rng, UniformStaysInRangeWithTheRightMoments) {
  Rng rng(7);
  constexpr int kSamples = 200000;
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const double u = rng.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum_sq += u * u;
    const double x = rng.uniform(-3.0, 5.0);
    ASSERT_GE(x, -3.0);
    ASSERT_LE(x, 5.0);
  }
  const double mean = sum / kSamples;
  EXPECT_NEAR(mean, 0.5, 0.005);
  EXPECT_NEAR(sum_sq / kSamples - mean * mean, 1.0 / 12.0, 0.002);
  EXPECT_EQ(Rng::from_state({0, 0, 0, 1ULL << 11}).uniform01(), 0.0);  // exact grid of 2^-53
}

TEST(Rng, NormalHasZeroMeanAndUnitVariance) {
  Rng rng(11);
  constexpr int kSamples = 200000;
  double sum = 0.0;
  double sum_sq = 0.0;
  int beyond_two_sigma = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double z = rng.normal();
    ASSERT_TRUE(std::isfinite(z));
    sum += z;
    sum_sq += z * z;
    if (std::abs(z) > 2.0) ++beyond_two_sigma;
  }
  const double mean = sum / kSamples;
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sum_sq / kSamples - mean * mean, 1.0, 0.015);
  EXPECT_NEAR(static_cast<double>(beyond_two_sigma) / kSamples, 0.0455, 0.003);
  Rng shifted(11);
  Rng plain(11);
  EXPECT_EQ(shifted.normal(2.0, 3.0), 2.0 + 3.0 * plain.normal());
}

TEST(Rng, PortableLogIsWithinTwoUlpOfTheLibraryLog) {
  Rng rng(3);
  for (int i = 0; i < 100000; ++i) {
    const int exponent = static_cast<int>(rng.next_u64() % 2000) - 1000;
    const double x = std::ldexp(0.5 + rng.uniform01(), exponent);
    const double expected = std::log(x);
    const double ulp = std::abs(std::nextafter(expected, kInf) - expected);
    ASSERT_LE(std::abs(pingpong::detail::portable_log(x) - expected), 2.0 * ulp) << "x = " << x;
  }
  EXPECT_EQ(pingpong::detail::portable_log(1.0), 0.0);
}

// ---------------------------------------------------------------------------------------------
// PSO: convergence

TEST(Pso, SphereConvergesFromAnOffCentreBox) {
  const Vec4 lower(-3.0, -2.0, -1.0, -4.0);
  const Vec4 upper(5.0, 7.0, 4.0, 2.0);
  const Vec4 optimum(1.5, -0.5, 0.7, 0.2);
  const auto sphere = [&](const Vec4& x) { return (x - optimum).squaredNorm(); };
  PsoOptions options;
  options.swarm = 30;
  options.iterations = 200;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    options.seed = seed;
    const PsoResult<4> result = pso_minimize(sphere, lower, upper, options);
    EXPECT_LT(result.best_cost, 1e-8) << "seed " << seed;
    EXPECT_LT((result.best - optimum).cwiseAbs().maxCoeff(), 1e-4) << "seed " << seed;
  }
}

TEST(Pso, RosenbrockReachesTheGlobalValleyForMostSeeds) {
  // 4-D Rosenbrock has a local minimum near (−0.78, 0.61, 0.38, 0.14) of cost ≈ 3.70 besides the
  // global one at (1, 1, 1, 1). With Clerc–Kennedy constriction coefficients, 60 particles and
  // 1000 steps, about 3 % of seeds end in the local basin (measured over 4000 seeds) and every
  // other seed below 0.03; the median is ≈ 1e-3.
  const Vec4 lower(-2.0, -1.5, -2.5, -2.0);
  const Vec4 upper(2.5, 2.0, 2.0, 3.0);
  PsoOptions options;
  options.swarm = 60;
  options.iterations = 1000;
  options.inertia = 0.7298;
  options.cognitive = 1.49618;
  options.social = 1.49618;
  PsoScratch<4> scratch;
  std::vector<double> costs;
  int in_global_valley = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    options.seed = seed;
    const PsoResult<4> result = pso_minimize(rosenbrock, lower, upper, options, scratch);
    costs.push_back(result.best_cost);
    EXPECT_LT(result.best_cost, 4.0) << "seed " << seed;  // one of the two basins' floors
    if (result.best_cost < 0.05) {
      ++in_global_valley;
      EXPECT_LT((result.best - Vec4::Ones()).cwiseAbs().maxCoeff(), 0.25) << "seed " << seed;
    }
  }
  EXPECT_GE(in_global_valley, 17);
  std::nth_element(costs.begin(), costs.begin() + 10, costs.end());
  EXPECT_LT(costs[10], 5e-3);
}

TEST(Pso, PaperModeMatchesTheReferenceImplementation) {
  // Defaults are MODEL §7's paper mode (10 particles, 20 steps, w = 0.6, C1 = C2 = 1.5). Golden
  // results from an independent Python port of the documented semantics and draw order; a
  // change here means the algorithm changed and seeded plans will no longer replay.
  const Vec4 lower(-3.0, -2.0, -1.0, -4.0);
  const Vec4 upper(5.0, 7.0, 4.0, 2.0);
  const Vec4 centre(1.5, -0.5, 0.7, 0.2);
  const auto cost = [&](const Vec4& x) {
    double sum = 0.0;
    for (int d = 0; d < 4; ++d) {
      const double e = x[d] - centre[d];
      sum = sum + e * e * static_cast<double>(d + 1);
    }
    return sum;
  };
  struct Golden {
    std::uint64_t seed;
    double cost;
    Vec4 best;
  };
  const Golden golden[] = {
      {1, 0x1.0eb4621e98fc7p-5,
       Vec4(0x1.80190f264a8d0p+0, -0x1.029995aac6e8cp-1, 0x1.6c5adb8120b3fp-1,
            0x1.c17ebe92907efp-4)},
      {2, 0x1.03d875e915a36p-6,
       Vec4(0x1.70ecbf06c17c5p+0, -0x1.20099f3c0a7f4p-1, 0x1.5ca0d687b7528p-1,
            0x1.d5e7f7d66c798p-3)},
      {3, 0x1.8af7a5744894dp-8,
       Vec4(0x1.8ca311e95e21fp+0, -0x1.0f7e381400212p-1, 0x1.72cb68e5af0f2p-1,
            0x1.98d30dc4fbf22p-3)},
  };
  for (const Golden& g : golden) {
    PsoOptions options;
    options.seed = g.seed;
    const PsoResult<4> result = pso_minimize(cost, lower, upper, options);
    EXPECT_EQ(bits(result.best_cost), bits(g.cost)) << "seed " << g.seed;
    EXPECT_TRUE(bitwise_equal(result.best, g.best)) << "seed " << g.seed;
    EXPECT_EQ(result.evaluations, 10 * 21);
  }
}

// ---------------------------------------------------------------------------------------------
// PSO: determinism

TEST(Pso, SameSeedIsBitIdenticalAndAnotherSeedIsNot) {
  const Vec4 lower = Vec4::Constant(-2.0);
  const Vec4 upper = Vec4::Constant(2.0);
  PsoOptions options;
  options.seed = 12345;
  const PsoResult<4> a = pso_minimize(rosenbrock, lower, upper, options);
  const PsoResult<4> b = pso_minimize(rosenbrock, lower, upper, options);
  EXPECT_TRUE(bitwise_equal(a.best, b.best));
  EXPECT_EQ(bits(a.best_cost), bits(b.best_cost));

  // A scratch left dirty by a bigger swarm does not leak into the next run.
  PsoScratch<4> scratch;
  PsoOptions big = options;
  big.swarm = 50;
  big.seed = 99;
  pso_minimize(rosenbrock, lower, upper, big, scratch);
  const PsoResult<4> c = pso_minimize(rosenbrock, lower, upper, options, scratch);
  EXPECT_TRUE(bitwise_equal(a.best, c.best));
  EXPECT_EQ(bits(a.best_cost), bits(c.best_cost));

  options.seed = 12346;
  const PsoResult<4> d = pso_minimize(rosenbrock, lower, upper, options);
  EXPECT_FALSE(bitwise_equal(a.best, d.best));
  EXPECT_NE(bits(a.best_cost), bits(d.best_cost));
}

// ---------------------------------------------------------------------------------------------
// PSO: the box

TEST(Pso, SwarmNeverLeavesTheBox) {
  // The minimum lies outside the box in dimensions 0 and 2, so the swarm presses on those walls.
  const Vec4 lower(-1.0, -2.0, 0.5, -0.25);
  const Vec4 upper(1.0, 3.0, 1.5, 0.75);
  const Vec4 target(10.0, 0.3, -10.0, 0.1);
  const auto distance = [&](const Vec4& x) { return (x - target).squaredNorm(); };
  const auto expect_inside = [&](const std::vector<Evaluation>& log) {
    for (const Evaluation& e : log) {
      for (int d = 0; d < 4; ++d) {
        ASSERT_GE(e.point[d], lower[d]) << "dimension " << d;
        ASSERT_LE(e.point[d], upper[d]) << "dimension " << d;
      }
    }
  };

  // A violent swarm (large inertia, pulls and initial velocities; outside the convergent
  // region) that overshoots in every dimension all the time.
  std::vector<Evaluation> log;
  PsoOptions violent;
  violent.swarm = 20;
  violent.iterations = 100;
  violent.inertia = 0.9;
  violent.cognitive = 2.0;
  violent.social = 2.0;
  violent.initial_velocity = 1.5;
  pso_minimize(recording(distance, log), lower, upper, violent);
  ASSERT_EQ(log.size(), 20u * 101u);
  expect_inside(log);
  long on_inner_walls = 0;  // walls the swarm is not pulled to: reached only by overshooting
  for (const Evaluation& e : log) {
    if (e.point[1] == lower[1] || e.point[1] == upper[1]) ++on_inner_walls;
  }
  EXPECT_GT(on_inner_walls, 100);

  // A converging swarm: absorbing walls clamp exactly onto the bound, so the best sits exactly
  // on the two walls it is pulled against, and at the optimum in the other dimensions.
  log.clear();
  PsoOptions options;
  options.swarm = 20;
  options.iterations = 100;
  const PsoResult<4> result = pso_minimize(recording(distance, log), lower, upper, options);
  expect_inside(log);
  EXPECT_EQ(result.best[0], upper[0]);
  EXPECT_EQ(result.best[2], lower[2]);
  EXPECT_NEAR(result.best[1], 0.3, 1e-6);
  EXPECT_NEAR(result.best[3], 0.1, 1e-6);
}

TEST(Pso, ADegenerateDimensionStaysFixed) {
  const Vec4 lower(-1.0, 0.25, -1.0, -1.0);
  const Vec4 upper(1.0, 0.25, 1.0, 1.0);
  std::vector<Evaluation> log;
  const auto cost = recording([](const Vec4& x) { return x.squaredNorm(); }, log);
  const PsoResult<4> result = pso_minimize(cost, lower, upper, PsoOptions{});
  for (const Evaluation& e : log) ASSERT_EQ(e.point[1], 0.25);
  EXPECT_EQ(result.best[1], 0.25);
}

TEST(Pso, WorksInOneDimension) {
  const PsoResult<1> result = pso_minimize([](const Vec1& x) { return std::cos(x[0]); }, Vec1(0.0),
                                           Vec1(6.0), PsoOptions{});
  EXPECT_NEAR(result.best[0], std::numbers::pi, 1e-2);
  EXPECT_NEAR(result.best_cost, -1.0, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// PSO: what it returns

TEST(Pso, ReturnsTheBestPointEvaluatedWithItsExactCost) {
  std::vector<Evaluation> log;
  const auto cost = recording(rosenbrock, log);
  PsoOptions options;
  options.swarm = 15;
  options.iterations = 40;
  options.seed = 5;
  const PsoResult<4> result =
      pso_minimize<4>(cost, Vec4::Constant(-2.0), Vec4::Constant(2.0), options);
  ASSERT_EQ(log.size(), 15u * 41u);
  EXPECT_EQ(result.evaluations, static_cast<long>(log.size()));
  const auto best = std::min_element(log.begin(), log.end(), [](const auto& a, const auto& b) {
    return a.cost < b.cost;
  });  // the first of equal minima, as the optimiser keeps the earliest
  EXPECT_EQ(bits(result.best_cost), bits(best->cost));
  EXPECT_TRUE(bitwise_equal(result.best, best->point));
}

TEST(Pso, TiesKeepTheEarliestPoint) {
  // A constant cost: no later point is strictly better than the first particle's first one.
  std::vector<Evaluation> log;
  const auto cost = recording([](const Vec4&) { return 1.0; }, log);
  const PsoResult<4> result = pso_minimize<4>(cost, Vec4::Zero(), Vec4::Ones(), PsoOptions{});
  EXPECT_EQ(result.best_cost, 1.0);
  EXPECT_TRUE(bitwise_equal(result.best, log.front().point));
}

TEST(Pso, ObserverSeesEveryIterationsBest) {
  struct Seen {
    int iteration;
    double cost;
    Vec4 best;
  };
  std::vector<Seen> seen;
  PsoOptions options;
  options.iterations = 30;
  const PsoResult<4> result =
      pso_minimize<4>(rosenbrock, Vec4::Constant(-2.0), Vec4::Constant(2.0), options,
                      [&](int iteration, double cost, const Vec4& best) {
                        seen.push_back({iteration, cost, best});
                      });
  ASSERT_EQ(seen.size(), 31u);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].iteration, static_cast<int>(i));
    EXPECT_EQ(seen[i].cost, rosenbrock(seen[i].best));
    if (i > 0) {
      EXPECT_LE(seen[i].cost, seen[i - 1].cost);
    }
  }
  EXPECT_EQ(bits(seen.back().cost), bits(result.best_cost));
  EXPECT_TRUE(bitwise_equal(seen.back().best, result.best));

  // With a scratch too, and the observer does not change the result.
  PsoScratch<4> scratch;
  int calls = 0;
  const PsoResult<4> observed =
      pso_minimize(rosenbrock, Vec4::Constant(-2.0), Vec4::Constant(2.0), options, scratch,
                   [&calls](int, double, const Vec4&) { ++calls; });
  EXPECT_EQ(calls, 31);
  EXPECT_EQ(bits(observed.best_cost), bits(result.best_cost));
}

TEST(Pso, CountsEvaluationsAsSwarmTimesIterationsPlusOne) {
  struct Case {
    int swarm;
    int iterations;
  };
  for (const Case c : {Case{1, 0}, Case{1, 5}, Case{10, 0}, Case{10, 20}, Case{7, 13}}) {
    long calls = 0;
    PsoOptions options;
    options.swarm = c.swarm;
    options.iterations = c.iterations;
    const PsoResult<4> result = pso_minimize<4>(
        [&calls](const Vec4& x) {
          ++calls;
          return x.squaredNorm();
        },
        Vec4::Constant(-1.0), Vec4::Constant(1.0), options);
    EXPECT_EQ(result.evaluations, static_cast<long>(c.swarm) * (c.iterations + 1));
    EXPECT_EQ(result.evaluations, calls);
    EXPECT_EQ(result.iterations_run, c.iterations);
  }
}

// ---------------------------------------------------------------------------------------------
// PSO: infinite and NaN costs

TEST(Pso, InfiniteEverywhereGivesTheFirstInitialPointAtInfinity) {
  std::vector<Evaluation> log;
  const auto cost = recording([](const Vec4&) { return kInf; }, log);
  const PsoResult<4> result =
      pso_minimize<4>(cost, Vec4::Constant(-1.0), Vec4::Constant(1.0), PsoOptions{});
  EXPECT_EQ(result.best_cost, kInf);
  EXPECT_TRUE(bitwise_equal(result.best, log.front().point));
  EXPECT_EQ(result.evaluations, 10 * 21);
}

TEST(Pso, InfiniteOutsideAFeasibleRegionFindsTheRegion) {
  // Feasible only where x0 > 0.6 (a fifth of the box's width); the unconstrained optimum is at 0.
  const auto cost = [](const Vec4& x) { return x[0] > 0.6 ? x.squaredNorm() : kInf; };
  PsoOptions options;
  options.swarm = 20;
  options.iterations = 100;
  const PsoResult<4> result =
      pso_minimize<4>(cost, Vec4::Constant(-1.0), Vec4::Constant(1.0), options);
  ASSERT_TRUE(std::isfinite(result.best_cost));
  EXPECT_GT(result.best[0], 0.6);
  EXPECT_NEAR(result.best[0], 0.6, 0.01);
  EXPECT_LT(result.best.tail<3>().cwiseAbs().maxCoeff(), 0.01);
}

TEST(Pso, NaNEverywhereIsTreatedAsInfinity) {
  std::vector<Evaluation> log;
  const auto cost = recording([](const Vec4&) { return kNaN; }, log);
  const PsoResult<4> result =
      pso_minimize<4>(cost, Vec4::Constant(-1.0), Vec4::Constant(1.0), PsoOptions{});
  EXPECT_EQ(result.best_cost, kInf);
  EXPECT_TRUE(bitwise_equal(result.best, log.front().point));
}

TEST(Pso, NaNNeverBecomesTheBest) {
  // NaN on the first evaluation: a naive `c < pbest_cost` would keep that NaN as particle 0's
  // best for ever (and as Gbest, if it were compared first).
  std::vector<Evaluation> log;
  const auto cost = recording(
      [&log](const Vec4& x) {
        return log.empty() ? kNaN : (x - Vec4::Constant(0.3)).squaredNorm();
      },
      log);
  PsoOptions options;
  options.swarm = 20;
  options.iterations = 100;
  const PsoResult<4> result =
      pso_minimize<4>(cost, Vec4::Constant(-1.0), Vec4::Constant(1.0), options);
  EXPECT_LT(result.best_cost, 1e-8);
  EXPECT_FALSE(bitwise_equal(result.best, log.front().point));

  // NaN in a region around the true optimum: the best found is outside it, with a real cost.
  const auto holed = [](const Vec4& x) { return x.norm() < 0.2 ? kNaN : x.squaredNorm(); };
  const PsoResult<4> around =
      pso_minimize<4>(holed, Vec4::Constant(-1.0), Vec4::Constant(1.0), options);
  ASSERT_FALSE(std::isnan(around.best_cost));
  EXPECT_GE(around.best.norm(), 0.2);
  EXPECT_EQ(around.best_cost, around.best.squaredNorm());
}

TEST(Pso, MinusInfinityIsAValidBest) {
  const auto cost = [](const Vec4& x) { return x[0] < -0.5 ? -kInf : x.squaredNorm(); };
  const PsoResult<4> result =
      pso_minimize<4>(cost, Vec4::Constant(-1.0), Vec4::Constant(1.0), PsoOptions{});
  EXPECT_EQ(result.best_cost, -kInf);
  EXPECT_LT(result.best[0], -0.5);
}

// ---------------------------------------------------------------------------------------------
// PSO: invalid input

// Expects pso_minimize to throw std::invalid_argument naming `field`, without calling the cost.
void expect_invalid(const PsoOptions& options, const Vec4& lower, const Vec4& upper,
                    const std::string& field) {
  int calls = 0;
  try {
    pso_minimize(
        [&calls](const Vec4&) {
          ++calls;
          return 0.0;
        },
        lower, upper, options);
    ADD_FAILURE() << "no exception for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos)
        << "message \"" << e.what() << "\" does not name " << field;
  }
  EXPECT_EQ(calls, 0);
}

TEST(Pso, InvalidOptionsThrowNamingTheField) {
  const Vec4 lower = Vec4::Constant(-1.0);
  const Vec4 upper = Vec4::Constant(1.0);
  const auto with = [](auto change) {
    PsoOptions options;
    change(options);
    return options;
  };
  expect_invalid(with([](PsoOptions& o) { o.swarm = 0; }), lower, upper, "options.swarm");
  expect_invalid(with([](PsoOptions& o) { o.swarm = -3; }), lower, upper, "options.swarm");
  expect_invalid(with([](PsoOptions& o) { o.iterations = -1; }), lower, upper,
                 "options.iterations");
  expect_invalid(with([](PsoOptions& o) { o.inertia = kNaN; }), lower, upper, "options.inertia");
  expect_invalid(with([](PsoOptions& o) { o.cognitive = kInf; }), lower, upper,
                 "options.cognitive");
  expect_invalid(with([](PsoOptions& o) { o.social = -kInf; }), lower, upper, "options.social");
  expect_invalid(with([](PsoOptions& o) { o.initial_velocity = -0.1; }), lower, upper,
                 "options.initial_velocity");
  expect_invalid(with([](PsoOptions& o) { o.initial_velocity = kNaN; }), lower, upper,
                 "options.initial_velocity");

  const PsoOptions ok;
  expect_invalid(ok, Vec4(-1.0, 2.0, -1.0, -1.0), upper, "lower[1]");
  expect_invalid(ok, Vec4(-1.0, -1.0, -kInf, -1.0), upper, "lower[2]");
  expect_invalid(ok, Vec4(-1.0, -1.0, -1.0, kNaN), upper, "lower[3]");
  expect_invalid(ok, lower, Vec4(1.0, 1.0, 1.0, kInf), "upper[3]");
  expect_invalid(ok, lower, Vec4(kNaN, 1.0, 1.0, 1.0), "upper[0]");
  const double huge = std::numeric_limits<double>::max();
  expect_invalid(ok, Vec4(-huge, -1.0, -1.0, -1.0), Vec4(huge, 1.0, 1.0, 1.0),
                 "upper[0] - lower[0]");

  // Edge cases that are valid.
  EXPECT_NO_THROW(pso_minimize([](const Vec4& x) { return x.sum(); }, upper, upper, ok));
  EXPECT_NO_THROW(
      pso_minimize([](const Vec4& x) { return x.sum(); }, lower, upper, with([](PsoOptions& o) {
                     o.swarm = 1;
                     o.iterations = 0;
                     o.initial_velocity = 0.0;
                   })));
}

TEST(PsoScratch, GrowsOnceAndNeverShrinks) {
  PsoScratch<4> scratch;
  EXPECT_EQ(scratch.capacity(), 0);
  PsoOptions options;
  options.swarm = 25;
  pso_minimize([](const Vec4& x) { return x.squaredNorm(); }, Vec4::Constant(-1.0),
               Vec4::Constant(1.0), options, scratch);
  EXPECT_EQ(scratch.capacity(), 25);
  options.swarm = 5;
  pso_minimize([](const Vec4& x) { return x.squaredNorm(); }, Vec4::Constant(-1.0),
               Vec4::Constant(1.0), options, scratch);
  EXPECT_EQ(scratch.capacity(), 25);
  EXPECT_EQ(PsoScratch<4>(12).capacity(), 12);
}

}  // namespace
}  // namespace pingpong::planner
