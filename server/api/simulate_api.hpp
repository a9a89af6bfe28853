// `simulate`: decode the request, fly the ball, encode the answer (CLI and POST /api/simulate).
#pragma once

#include <vector>

#include "engine/physics/simulator.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::api {

struct SimulateRequest {
  physics::BallState ball;
  physics::SimulationParams params;
  std::vector<double> times;  // empty: every `kDefaultSampleStep` from 0 to the end
};

inline constexpr double kDefaultSampleStep = 0.01;  // [s]
inline constexpr double kMaxDuration = 60.0;       // [s]
inline constexpr std::size_t kMaxTimes = 100000;

SimulateRequest decode_simulate(const json& request);
json run_simulate(const SimulateRequest& request);

}  // namespace pingpong::api
