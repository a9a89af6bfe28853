#include "engine/world/camera.hpp"

#include <algorithm>
#include <cmath>

namespace pingpong::world {

std::vector<Frame> take_frames(const physics::Trajectory& trajectory,
                               const physics::SimulationParams& params, double end_time,
                               const CameraParams& camera, Rng& rng) {
  std::vector<Frame> frames;
  if (!(camera.rate > 0.0) || !(end_time >= 0.0)) return frames;
  // A dead ball (net, floor) is not tracked past its end.
  const double last = trajectory.ended_early ? std::min(end_time, trajectory.end_time) : end_time;
  // k / rate rather than a running sum, so frame times do not drift by rounding.
  const auto count = static_cast<long>(std::floor(last * camera.rate + 1e-9)) + 1;
  std::vector<double> times(static_cast<std::size_t>(count));
  for (long k = 0; k < count; ++k) {
    times[static_cast<std::size_t>(k)] = static_cast<double>(k) / camera.rate;
  }
  const std::vector<BallState> truth = physics::sample(trajectory, params, times);
  frames.reserve(times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    Frame f;
    f.time_taken = times[k];
    f.time_available = times[k] + camera.latency;
    const double ex = rng.normal();
    const double ey = rng.normal();
    const double ez = rng.normal();
    f.position = truth[k].position + camera.sigma * Vec3(ex, ey, ez);
    frames.push_back(f);
  }
  return frames;
}

physics::SimulationParams world_simulation(const WorldCoefficients& coefficients,
                                           const physics::TableParams& table, double duration) {
  physics::SimulationParams sim;
  sim.model = physics::FlightModelKind::kWorld;
  sim.world = coefficients.flight;
  sim.table_contact = coefficients.table;
  sim.table = table;
  sim.duration = duration;
  return sim;
}

std::vector<Frame> take_frames(const WorldCoefficients& coefficients, const BallState& initial,
                               const physics::TableParams& table, double end_time,
                               const CameraParams& camera, Rng& rng) {
  const physics::SimulationParams sim =
      world_simulation(coefficients, table, std::max(end_time, 0.0) + 1e-3);
  return take_frames(physics::simulate(initial, sim), sim, end_time, camera, rng);
}

}  // namespace pingpong::world
