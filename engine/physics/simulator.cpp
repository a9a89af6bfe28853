#include "engine/physics/simulator.hpp"

#include <algorithm>
#include <array>
#include <numeric>

#include "engine/physics/contact.hpp"
#include "engine/physics/linear_flight.hpp"
#include "engine/physics/world_flight.hpp"

namespace pingpong::physics {
namespace {

enum PlaneIndex { kTablePlane = 0, kNetPlane = 1, kFloorPlane = 2 };

template <typename Flight>
Trajectory simulate_in(const BallState& initial, const SimulationParams& params,
                       const auto& make_flight) {
  const TableParams& table = params.table;
  Trajectory out;
  BallState state = initial;
  double t = 0.0;
  int bounces = 0;
  // Whether the table plane is live: a ball that fell past the table's edge is below the
  // surface and can only meet the floor.
  bool above_table_plane = true;
  while (t < params.duration) {
    out.segments.push_back({t, params.duration, state});
    const Flight flight = make_flight(state);
    std::array<Plane, 3> planes{Plane::table(), Plane::net(), Plane::floor(table.floor_z)};
    const std::span<const Plane> live =
        above_table_plane ? std::span<const Plane>(planes) : std::span<const Plane>();
    std::optional<Crossing> hit;
    if (above_table_plane) {
      hit = flight.first_event(live, params.duration - t);
    } else {
      const std::array<Plane, 2> below{Plane::net(), Plane::floor(table.floor_z)};
      hit = flight.first_event(below, params.duration - t);
      if (hit) hit->plane += 1;  // re-index onto kNetPlane / kFloorPlane
    }
    if (!hit) break;
    const double when = t + hit->time;
    const BallState& at = hit->state;
    const double x = at.position.x(), y = at.position.y(), z = at.position.z();
    if (hit->plane == kNetPlane) {
      // The net stands on the table from the surface up to its top, over |x| ≤ its half-span.
      const bool into_net = table.in_net(x, z);
      if (!into_net) {
        // Passed over or around the net: fly on from here.
        out.segments.back().end_time = when;
        state = at;
        t = when;
        continue;
      }
      out.events.push_back({TrajectoryEvent::Type::kNet, when, at, false, side_of(y)});
      out.segments.back().end_time = when;
      out.end_time = when;
      out.ended_early = true;
      return out;
    }
    if (hit->plane == kFloorPlane) {
      out.events.push_back({TrajectoryEvent::Type::kFloor, when, at, false, side_of(y)});
      out.segments.back().end_time = when;
      out.end_time = when;
      out.ended_early = true;
      return out;
    }
    // The table plane, z = 0 falling.
    out.segments.back().end_time = when;
    t = when;
    if (!table.on_table(x, y)) {
      above_table_plane = false;
      state = at;
      continue;
    }
    BallState after = at;
    after.position.z() = 0.0;
    const auto bounced = table_contact(after, params.table_contact);
    if (bounced) after = *bounced;
    out.events.push_back({TrajectoryEvent::Type::kBounce, when, after, true, side_of(y)});
    state = after;
    if (++bounces >= params.max_bounces || !(after.velocity.z() > 1e-6)) {
      // Settled: it no longer leaves the surface; the flight model has nothing more to say.
      out.end_time = when;
      out.ended_early = true;
      return out;
    }
  }
  out.end_time = params.duration;
  if (!out.segments.empty()) out.segments.back().end_time = params.duration;
  return out;
}

}  // namespace

Trajectory simulate(const BallState& initial, const SimulationParams& params) {
  if (params.model == FlightModelKind::kWorld) {
    return simulate_in<WorldFlight>(
        initial, params, [&](const BallState& s) { return WorldFlight(params.world, s); });
  }
  return simulate_in<LinearFlight>(
      initial, params, [&](const BallState& s) { return LinearFlight(params.linear, s); });
}

std::vector<BallState> sample(const Trajectory& trajectory, const SimulationParams& params,
                              const std::vector<double>& times) {
  std::vector<BallState> out(times.size());
  if (trajectory.segments.empty()) {
    return out;
  }
  std::vector<std::size_t> order(times.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return times[a] < times[b];
  });
  // The final state: at the terminal event (net, floor, settled) or at the end of the last
  // segment.
  const auto& last = trajectory.segments.back();
  auto final_state = [&]() -> BallState {
    if (trajectory.ended_early && !trajectory.events.empty()) return trajectory.events.back().state;
    if (params.model == FlightModelKind::kWorld) {
      return WorldFlight(params.world, last.start).state_at(last.end_time - last.start_time);
    }
    return LinearFlight(params.linear, last.start).state_at(last.end_time - last.start_time);
  };
  std::optional<BallState> final_cached;
  std::size_t seg = 0;
  // One world flight per segment, integrated once and read at every sample time in it.
  std::optional<WorldFlight> world;
  std::size_t world_seg = static_cast<std::size_t>(-1);
  for (std::size_t idx : order) {
    const double t = std::max(times[idx], 0.0);
    if (t >= trajectory.end_time && trajectory.ended_early) {
      if (!final_cached) final_cached = final_state();
      out[idx] = *final_cached;
      continue;
    }
    while (seg + 1 < trajectory.segments.size() && trajectory.segments[seg + 1].start_time <= t) {
      ++seg;
    }
    const TrajectorySegment& s = trajectory.segments[seg];
    const double local = std::min(t, s.end_time) - s.start_time;
    if (params.model == FlightModelKind::kPlanner) {
      out[idx] = LinearFlight(params.linear, s.start).state_at(local);
      continue;
    }
    if (world_seg != seg) {
      world_seg = seg;
      world.emplace(params.world, s.start);
    }
    out[idx] = world->state_at(local);
  }
  return out;
}

const char* to_string(TrajectoryEvent::Type type) {
  switch (type) {
    case TrajectoryEvent::Type::kBounce:
      return "bounce";
    case TrajectoryEvent::Type::kNet:
      return "net";
    case TrajectoryEvent::Type::kFloor:
      return "floor";
  }
  return "?";
}

const char* to_string(Side side) { return side == Side::kOpponent ? "opponent" : "robot"; }

}  // namespace pingpong::physics
