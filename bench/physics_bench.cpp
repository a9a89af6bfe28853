// Physics engine latency: ns per call of the planner's closed-form flight (construction,
// state_at, kinematics_at, the table crossing), per racket contact and per world-flight landing.
// Every benchmark cycles through 64 slightly different typical post-strike balls (a strike at
// z ≈ 0.25 m over the robot's half, v ≈ (0.3, 6, 1.5) m/s, ω ≈ (−50, 0, 20) rad/s) and times,
// so the compiler cannot fold the work away; results go through benchmark::DoNotOptimize.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include <benchmark/benchmark.h>

#include "engine/physics/contact.hpp"
#include "engine/physics/linear_flight.hpp"
#include "engine/physics/plane.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/physics/types.hpp"
#include "engine/physics/world_flight.hpp"

namespace {

using namespace pingpong::physics;

constexpr std::size_t kCount = 64;  // a power of two: index with & (kCount − 1)

// A tiny deterministic generator (splitmix64) for the input jitter.
class Jitter {
 public:
  explicit Jitter(std::uint64_t seed) : state_(seed) {}
  double uniform(double lo, double hi) {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return lo + (hi - lo) * static_cast<double>(z >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

std::array<BallState, kCount> post_strike_balls() {
  Jitter j(20261213);
  std::array<BallState, kCount> out;
  for (auto& b : out) {
    b.position = {0.1 + j.uniform(-0.05, 0.05), -1.0 + j.uniform(-0.1, 0.1),
                  0.25 + j.uniform(-0.02, 0.02)};
    b.velocity = {0.3 + j.uniform(-0.1, 0.1), 6.0 + j.uniform(-0.3, 0.3),
                  1.5 + j.uniform(-0.1, 0.1)};
    b.spin = {-50.0 + j.uniform(-5.0, 5.0), j.uniform(-5.0, 5.0), 20.0 + j.uniform(-5.0, 5.0)};
  }
  return out;
}

// Balls arriving at the racket: moving towards the robot (−y), and racket velocities.
std::array<BallState, kCount> incoming_balls() {
  Jitter j(7);
  std::array<BallState, kCount> out;
  for (auto& b : out) {
    b.position = {j.uniform(-0.5, 0.5), j.uniform(-1.4, -1.0), j.uniform(0.1, 0.4)};
    b.velocity = {j.uniform(-1.0, 1.0), j.uniform(-5.0, -3.0), j.uniform(-1.0, 1.0)};
    b.spin = {j.uniform(-150.0, 150.0), j.uniform(-150.0, 150.0), j.uniform(-150.0, 150.0)};
  }
  return out;
}

std::array<Vec3, kCount> racket_velocities() {
  Jitter j(11);
  std::array<Vec3, kCount> out;
  for (auto& v : out) v = {j.uniform(-1.0, 1.0), j.uniform(0.5, 3.0), j.uniform(-0.5, 2.0)};
  return out;
}

std::array<double, kCount> flight_times() {
  Jitter j(3);
  std::array<double, kCount> out;
  for (auto& t : out) t = j.uniform(0.0, 0.5);
  return out;
}

template <typename Flight, typename Params>
std::array<std::optional<Flight>, kCount> flights(const Params& params) {
  const auto balls = post_strike_balls();
  std::array<std::optional<Flight>, kCount> out;
  for (std::size_t i = 0; i < kCount; ++i) out[i].emplace(params, balls[i]);
  return out;
}

void BM_LinearFlightConstruct(benchmark::State& state) {
  const auto balls = post_strike_balls();
  const LinearFlightParams params;
  std::size_t i = 0;
  for (auto _ : state) {
    LinearFlight flight(params, balls[i]);
    benchmark::DoNotOptimize(flight);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_LinearFlightConstruct);

void BM_LinearFlightStateAt(benchmark::State& state) {
  const auto fl = flights<LinearFlight>(LinearFlightParams{});
  const auto times = flight_times();
  std::size_t i = 0;
  for (auto _ : state) {
    BallState s = fl[i]->state_at(times[i]);
    benchmark::DoNotOptimize(s);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_LinearFlightStateAt);

// State queries through `query` (kinematics_at, or the closed form alone) over 64 flights.
void kinematics_loop(benchmark::State& state,
                     void (LinearFlight::*query)(double, Vec3*, Vec3*) const) {
  const auto fl = flights<LinearFlight>(LinearFlightParams{});
  const auto times = flight_times();
  std::size_t i = 0;
  for (auto _ : state) {
    Vec3 p, v;
    ((*fl[i]).*query)(times[i], &p, &v);
    benchmark::DoNotOptimize(p);
    benchmark::DoNotOptimize(v);
    i = (i + 1) & (kCount - 1);
  }
}

void BM_LinearFlightKinematicsAt(benchmark::State& state) {
  kinematics_loop(state, &LinearFlight::kinematics_at);
}
BENCHMARK(BM_LinearFlightKinematicsAt);

// The same by the closed form alone (exp, sincos): what kinematics_at did before issue 17.
void BM_LinearFlightClosedFormKinematicsAt(benchmark::State& state) {
  kinematics_loop(state, &LinearFlight::closed_form_kinematics_at);
}
BENCHMARK(BM_LinearFlightClosedFormKinematicsAt);

void BM_LinearFlightPositionAt(benchmark::State& state) {
  const auto fl = flights<LinearFlight>(LinearFlightParams{});
  const auto times = flight_times();
  std::size_t i = 0;
  for (auto _ : state) {
    Vec3 p = fl[i]->position_at(times[i]);
    benchmark::DoNotOptimize(p);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_LinearFlightPositionAt);

// The landing of a post-strike ball: the first falling crossing of z = 0 in (0, 3] s.
void BM_LinearFlightFirstCrossingTable(benchmark::State& state) {
  const auto fl = flights<LinearFlight>(LinearFlightParams{});
  const Plane table = Plane::table();
  std::size_t i = 0;
  for (auto _ : state) {
    auto t = fl[i]->first_crossing(table, 0.0, 3.0);
    benchmark::DoNotOptimize(t);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_LinearFlightFirstCrossingTable);

// The same, building the flight each time (what a planner's cost function does per particle).
void BM_LinearFlightConstructAndLand(benchmark::State& state) {
  const auto balls = post_strike_balls();
  const LinearFlightParams params;
  const Plane table = Plane::table();
  std::size_t i = 0;
  for (auto _ : state) {
    const LinearFlight flight(params, balls[i]);
    auto t = flight.first_crossing(table, 0.0, 3.0);
    benchmark::DoNotOptimize(t);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_LinearFlightConstructAndLand);

// Table, net and floor together: the simulator's per-segment query.
void BM_LinearFlightFirstEvent3Planes(benchmark::State& state) {
  const auto fl = flights<LinearFlight>(LinearFlightParams{});
  const std::array<Plane, 3> planes{Plane::table(), Plane::net(), Plane::floor()};
  std::size_t i = 0;
  for (auto _ : state) {
    auto ev = fl[i]->first_event(planes, 3.0);
    benchmark::DoNotOptimize(ev);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_LinearFlightFirstEvent3Planes);

void BM_RacketContact(benchmark::State& state) {
  const auto balls = incoming_balls();
  const auto rackets = racket_velocities();
  std::size_t i = 0;
  for (auto _ : state) {
    auto out = racket_contact(balls[i], rackets[(i * 7) & (kCount - 1)]);
    benchmark::DoNotOptimize(out);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_RacketContact);

void BM_TableContact(benchmark::State& state) {
  auto balls = post_strike_balls();
  for (auto& b : balls) b.velocity.z() = -b.velocity.z();  // arriving at the table
  std::size_t i = 0;
  for (auto _ : state) {
    auto out = table_contact(balls[i]);
    benchmark::DoNotOptimize(out);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_TableContact);

// The world's landing of a post-strike ball: Arg 0 the adaptive Dormand–Prince (the default),
// Arg 1 the fixed 1 ms RK4 reference; the event located to 1e-7 s on each.
WorldFlightParams world_params(std::int64_t integrator) {
  WorldFlightParams params;
  if (integrator == 1) params.integrator = WorldFlightParams::Integrator::kRk4;
  return params;
}

void BM_WorldFlightLanding(benchmark::State& state) {
  const auto balls = post_strike_balls();
  const WorldFlightParams params = world_params(state.range(0));
  state.SetLabel(state.range(0) == 0 ? "adaptive" : "rk4 1 ms");
  const std::array<Plane, 1> table{Plane::table()};
  std::size_t i = 0;
  for (auto _ : state) {
    const WorldFlight flight(params, balls[i]);
    auto ev = flight.first_event(table, 3.0);
    benchmark::DoNotOptimize(ev);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_WorldFlightLanding)->Arg(0)->Arg(1);

// Ten states read along one world flight (a display's or a camera's samples).
void BM_WorldFlightTenStates(benchmark::State& state) {
  const auto balls = post_strike_balls();
  const WorldFlightParams params = world_params(state.range(0));
  state.SetLabel(state.range(0) == 0 ? "adaptive" : "rk4 1 ms");
  std::size_t i = 0;
  for (auto _ : state) {
    const WorldFlight flight(params, balls[i]);
    for (int k = 1; k <= 10; ++k) {
      BallState s = flight.state_at(0.05 * k);
      benchmark::DoNotOptimize(s);
    }
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_WorldFlightTenStates)->Arg(0)->Arg(1);

void BM_WorldFlightStep(benchmark::State& state) {
  const auto balls = post_strike_balls();
  const WorldFlight flight(WorldFlightParams{}, balls[0]);
  std::size_t i = 0;
  for (auto _ : state) {
    BallState s = flight.step(balls[i], 1e-3);
    benchmark::DoNotOptimize(s);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_WorldFlightStep);

// A whole trajectory to the floor (bounces, net, floor): Arg 0 the planner's model, 1 the
// world's adaptive integrator, 2 the world's 1 ms RK4.
void BM_Simulate(benchmark::State& state) {
  const auto balls = post_strike_balls();
  SimulationParams params;
  params.model = state.range(0) == 0 ? FlightModelKind::kPlanner : FlightModelKind::kWorld;
  params.world = world_params(state.range(0) == 2 ? 1 : 0);
  state.SetLabel(state.range(0) == 0   ? "planner"
                 : state.range(0) == 1 ? "world adaptive"
                                       : "world rk4 1 ms");
  std::size_t i = 0;
  for (auto _ : state) {
    Trajectory tr = simulate(balls[i], params);
    benchmark::DoNotOptimize(tr);
    i = (i + 1) & (kCount - 1);
  }
}
BENCHMARK(BM_Simulate)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

}  // namespace
