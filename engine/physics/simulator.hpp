// A trajectory simulator: flies a ball through table bounces, a net hit and the floor, in
// either flight model, and reports its events (MODEL §5).
#pragma once

#include <vector>

#include "engine/physics/types.hpp"

namespace pingpong::physics {

enum class FlightModelKind { kPlanner, kWorld };

struct SimulationParams {
  FlightModelKind model = FlightModelKind::kPlanner;
  LinearFlightParams linear;
  WorldFlightParams world;
  ContactParams table_contact = kTableContact;
  TableParams table;
  double duration = 3.0;  // [s] flight simulated from the initial state
  int max_bounces = 64;   // a ball that keeps bouncing longer than this is taken as settled
};

struct TrajectoryEvent {
  enum class Type { kBounce, kNet, kFloor };
  Type type = Type::kBounce;
  double time = 0.0;  // [s] from the initial state
  // Just after the event: after the table contact for a bounce; the arriving state for the
  // net and the floor (they end the trajectory, so nothing follows).
  BallState state;
  bool on_table = false;
  Side side = Side::kRobot;
};

// The flight between two events: it starts at `start_time` in `start` and lasts until
// `end_time` (the next event or the end of the simulation).
struct TrajectorySegment {
  double start_time = 0.0;
  double end_time = 0.0;
  BallState start;
};

struct Trajectory {
  std::vector<TrajectoryEvent> events;
  std::vector<TrajectorySegment> segments;
  double end_time = 0.0;  // when the simulation stops: duration, or the net or floor hit
  bool ended_early = false;  // the ball hit the net or the floor (or settled) before `duration`
};

Trajectory simulate(const BallState& initial, const SimulationParams& params);

// The ball's state at each of `times` (any order) along `trajectory`. A time after the
// trajectory's end gives the final state (the ball at its last event, or at `end_time`).
std::vector<BallState> sample(const Trajectory& trajectory, const SimulationParams& params,
                              const std::vector<double>& times);

const char* to_string(TrajectoryEvent::Type type);
const char* to_string(Side side);

}  // namespace pingpong::physics
