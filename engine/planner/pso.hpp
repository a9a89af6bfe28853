// A generic particle swarm optimiser over a box in R^N (MODEL §7; paper §III, eqs. 1–2):
//
//     V_i = w·V_{i−1} + C1·r1·(Pbest − p_{i−1}) + C2·r2·(Gbest − p_{i−1});   p_i = p_{i−1} + V_i
//
// Choices the paper leaves open, fixed here:
// - Gbest is updated synchronously: every particle of an iteration moves with the Gbest of the
//   previous iteration; Gbest is updated once the whole swarm has been evaluated. (Each
//   particle's Pbest is its own and is updated right after its evaluation.) The result does not
//   depend on the order in which a swarm's evaluations would be done.
// - Iteration 0 is the evaluation of the initial swarm; then `iterations` update steps follow,
//   each moving and evaluating every particle: evaluations = swarm · (iterations + 1).
// - Initial positions are uniform in the box; initial velocities uniform in
//   ±initial_velocity·(upper − lower), per dimension.
// - Absorbing walls: after each move a coordinate outside [lower, upper] is clamped to the bound
//   it crossed and that velocity component set to zero, so particles never leave the box.
// - f(p) < f(Pbest) strictly, so ties keep the older point. NaN costs count as +inf: they never
//   become a best. A particle that only ever sees +inf keeps its initial position as Pbest.
// - The result is the best point ever evaluated (the earliest, on ties) with the cost it was
//   given, never re-evaluated. If no evaluation was below +inf: the first particle's initial
//   position, with cost +inf.
// - Random draws, all from one Rng seeded with `seed`, in this order: for each particle, its N
//   position coordinates then its N velocity components; then per iteration, per particle, per
//   dimension, r1 then r2. Same inputs and seed give the same result, bit for bit.
//
// No allocation: all particle storage lives in a PsoScratch, which grows only when a call needs
// more particles than it has ever held. After one call with a given swarm size, later calls with
// that scratch and at most that swarm size allocate nothing (as long as the cost and observer
// do not).
#pragma once

#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "engine/core/random.hpp"

namespace pingpong::planner {

struct PsoOptions {
  int swarm = 10;                 // particles [-], ≥ 1
  int iterations = 20;            // update steps after the initial evaluation [-], ≥ 0
  double inertia = 0.6;           // w [-]
  double cognitive = 1.5;         // C1, pull towards the particle's own best [-]
  double social = 1.5;            // C2, pull towards the swarm's best [-]
  std::uint64_t seed = 1;         // seed of the Rng that draws every random number
  double initial_velocity = 0.1;  // initial V ~ U(−f, f)·(upper − lower) per dimension [-], ≥ 0
};

template <int N>
struct PsoResult {
  Eigen::Matrix<double, N, 1> best;                            // best point evaluated
  double best_cost = std::numeric_limits<double>::infinity();  // its cost, as returned
  long evaluations = 0;    // calls of the cost function: swarm · (iterations + 1)
  int iterations_run = 0;  // update steps done after iteration 0 (= options.iterations)
};

// Storage for the swarm, reused across calls so that the optimiser allocates nothing.
template <int N>
class PsoScratch {
 public:
  static_assert(N >= 1, "PsoScratch needs a fixed, positive dimension");
  using Vector = Eigen::Matrix<double, N, 1>;

  struct Particle {
    Vector position;
    Vector velocity;
    Vector best;           // Pbest
    double best_cost = 0;  // f(Pbest), NaN already mapped to +inf
  };

  PsoScratch() = default;
  explicit PsoScratch(int swarm) { reserve(swarm); }

  // Make room for `swarm` particles; allocates only if it never held that many. Never shrinks.
  void reserve(int swarm) {
    if (swarm > 0 && particles_.size() < static_cast<std::size_t>(swarm)) {
      particles_.resize(static_cast<std::size_t>(swarm));
    }
  }

  int capacity() const { return static_cast<int>(particles_.size()); }
  Particle& particle(int i) { return particles_[static_cast<std::size_t>(i)]; }
  const Particle& particle(int i) const { return particles_[static_cast<std::size_t>(i)]; }

 private:
  std::vector<Particle> particles_;
};

// The default observer: does nothing, and compiles to nothing.
struct PsoNoObserver {
  template <int N>
  void operator()(int /*iteration*/, double /*best_cost*/,
                  const Eigen::Matrix<double, N, 1>& /*best*/) const noexcept {}
};

// What pso_minimize accepts: a cost f(p) → double, or f(p, cutoff) → double, and an observer
// (iteration, best_cost, best). The second form is given the particle's f(Pbest) (+∞ for the
// initial swarm): below it, it must answer the exact cost; at or above it, any value ≥ cutoff
// will do (it only decides that Pbest stays), so a cost can skip work that cannot matter. The
// swarm moves exactly as with the exact cost.
template <class F, int N>
concept PsoCostFunction = requires(F& f, const Eigen::Matrix<double, N, 1>& p) {
  { f(p) } -> std::convertible_to<double>;
} || requires(F& f, const Eigen::Matrix<double, N, 1>& p, double cutoff) {
  { f(p, cutoff) } -> std::convertible_to<double>;
};
template <class F, int N>
concept PsoObserverFunction = requires(F& f, int iteration, double cost,
                                       const Eigen::Matrix<double, N, 1>& best) {
  f(iteration, cost, best);
};

namespace detail {

inline std::string pso_number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

[[noreturn]] inline void pso_invalid(const std::string& message) {
  throw std::invalid_argument("pso_minimize: " + message);
}

template <int N>
void pso_validate(const Eigen::Matrix<double, N, 1>& lower,
                  const Eigen::Matrix<double, N, 1>& upper, const PsoOptions& options) {
  if (options.swarm < 1) {
    pso_invalid("options.swarm must be >= 1 (got " + std::to_string(options.swarm) + ")");
  }
  if (options.iterations < 0) {
    pso_invalid("options.iterations must be >= 0 (got " + std::to_string(options.iterations) + ")");
  }
  const std::pair<const char*, double> coefficients[] = {
      {"inertia", options.inertia},
      {"cognitive", options.cognitive},
      {"social", options.social},
      {"initial_velocity", options.initial_velocity}};
  for (const auto& [name, value] : coefficients) {
    if (!std::isfinite(value)) {
      pso_invalid(std::string("options.") + name + " must be finite (got " + pso_number(value) +
                  ")");
    }
  }
  if (options.initial_velocity < 0.0) {
    pso_invalid("options.initial_velocity must be >= 0 (got " +
                pso_number(options.initial_velocity) + ")");
  }
  for (int d = 0; d < N; ++d) {
    const std::string index = "[" + std::to_string(d) + "]";
    if (!std::isfinite(lower[d])) {
      pso_invalid("lower" + index + " must be finite (got " + pso_number(lower[d]) + ")");
    }
    if (!std::isfinite(upper[d])) {
      pso_invalid("upper" + index + " must be finite (got " + pso_number(upper[d]) + ")");
    }
    if (lower[d] > upper[d]) {
      pso_invalid("lower" + index + " (" + pso_number(lower[d]) + ") must be <= upper" + index +
                  " (" + pso_number(upper[d]) + ")");
    }
    if (!std::isfinite(upper[d] - lower[d])) {
      pso_invalid("upper" + index + " - lower" + index + " must be finite (the box is too wide)");
    }
  }
}

// cost(p, cutoff) when the cost takes a cutoff, else cost(p).
template <class Cost, class Vector>
double pso_cost(Cost& cost, const Vector& p, double cutoff) {
  if constexpr (std::is_invocable_v<Cost&, const Vector&, double>) {
    return cost(p, cutoff);
  } else {
    return cost(p);
  }
}

// NaN → +inf, so that a NaN cost compares as the worst possible.
inline double pso_sanitise(double cost) {
  return std::isnan(cost) ? std::numeric_limits<double>::infinity() : cost;
}

// Absorbing wall. `!(x >= lo)` also catches a NaN coordinate (from overflowing velocities).
inline void pso_clamp(double& x, double& v, double lo, double hi) {
  if (!(x >= lo)) {
    x = lo;
    v = 0.0;
  } else if (x > hi) {
    x = hi;
    v = 0.0;
  }
}

}  // namespace detail

// Minimise `cost` (callable as double(const Eigen::Matrix<double, N, 1>&)) over the box
// [lower, upper]. `observer(iteration, best_cost, best)` is called after iteration 0 and after
// each update step (iterations + 1 calls) with the swarm's best so far.
// Throws std::invalid_argument, naming the field, for invalid options or bounds; exceptions from
// the cost or the observer pass through (the scratch stays valid, its contents unspecified).
// N comes from the scratch, so the bounds may be Eigen expressions (e.g. Vector4d::Constant(1)).
// Nothing is allocated once the scratch holds options.swarm particles.
template <int N, PsoCostFunction<N> Cost, PsoObserverFunction<N> Observer = PsoNoObserver>
PsoResult<N> pso_minimize(Cost&& cost,
                          const std::type_identity_t<Eigen::Matrix<double, N, 1>>& lower,
                          const std::type_identity_t<Eigen::Matrix<double, N, 1>>& upper,
                          const PsoOptions& options, PsoScratch<N>& scratch,
                          Observer&& observer = Observer{}) {
  static_assert(N >= 1, "pso_minimize needs a fixed, positive dimension");
  using Vector = Eigen::Matrix<double, N, 1>;
  detail::pso_validate<N>(lower, upper, options);
  scratch.reserve(options.swarm);

  const int swarm = options.swarm;
  const Vector width = upper - lower;
  Rng rng(options.seed);
  PsoResult<N> result;

  // Iteration 0: the initial swarm.
  for (int i = 0; i < swarm; ++i) {
    auto& particle = scratch.particle(i);
    for (int d = 0; d < N; ++d) {
      double x = lower[d] + width[d] * rng.uniform01();
      double unused = 0.0;
      detail::pso_clamp(x, unused, lower[d], upper[d]);  // rounding could give upper + ulp
      particle.position[d] = x;
    }
    for (int d = 0; d < N; ++d) {
      const double f = options.initial_velocity;
      particle.velocity[d] = rng.uniform(-f, f) * width[d];
    }
    particle.best = particle.position;
    particle.best_cost = detail::pso_sanitise(detail::pso_cost(
        cost, std::as_const(particle.position), std::numeric_limits<double>::infinity()));
    ++result.evaluations;
  }
  int gbest = 0;  // index of the particle whose Pbest is Gbest
  for (int i = 1; i < swarm; ++i) {
    if (scratch.particle(i).best_cost < scratch.particle(gbest).best_cost) gbest = i;
  }
  // Gbest is copied: it must not change while the swarm moves with it.
  Vector gbest_position = scratch.particle(gbest).best;
  double gbest_cost = scratch.particle(gbest).best_cost;
  observer(0, gbest_cost, std::as_const(gbest_position));

  for (int iteration = 1; iteration <= options.iterations; ++iteration) {
    for (int i = 0; i < swarm; ++i) {
      auto& particle = scratch.particle(i);
      for (int d = 0; d < N; ++d) {
        const double r1 = rng.uniform01();
        const double r2 = rng.uniform01();
        const double p = particle.position[d];
        double v = options.inertia * particle.velocity[d] +
                   options.cognitive * r1 * (particle.best[d] - p) +
                   options.social * r2 * (gbest_position[d] - p);
        double x = p + v;
        detail::pso_clamp(x, v, lower[d], upper[d]);
        particle.position[d] = x;
        particle.velocity[d] = v;
      }
      const double c = detail::pso_sanitise(
          detail::pso_cost(cost, std::as_const(particle.position), particle.best_cost));
      ++result.evaluations;
      if (c < particle.best_cost) {
        particle.best = particle.position;
        particle.best_cost = c;
      }
    }
    // Synchronous Gbest: strictly better only, scanning in particle order, so ties keep the
    // earliest point evaluated.
    for (int i = 0; i < swarm; ++i) {
      const auto& particle = scratch.particle(i);
      if (particle.best_cost < gbest_cost) {
        gbest_position = particle.best;
        gbest_cost = particle.best_cost;
      }
    }
    observer(iteration, gbest_cost, std::as_const(gbest_position));
    result.iterations_run = iteration;
  }

  result.best = gbest_position;
  result.best_cost = gbest_cost;
  return result;
}

// The same, with a scratch of its own (allocates). N is deduced from fixed-size bounds; give it
// explicitly (pso_minimize<4>(...)) to pass Eigen expressions.
template <int N, PsoCostFunction<N> Cost, PsoObserverFunction<N> Observer = PsoNoObserver>
PsoResult<N> pso_minimize(Cost&& cost, const Eigen::Matrix<double, N, 1>& lower,
                          const Eigen::Matrix<double, N, 1>& upper,
                          const PsoOptions& options = PsoOptions{},
                          Observer&& observer = Observer{}) {
  PsoScratch<N> scratch;
  return pso_minimize<N>(std::forward<Cost>(cost), lower, upper, options, scratch,
                         std::forward<Observer>(observer));
}

}  // namespace pingpong::planner
