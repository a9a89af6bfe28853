// Where a struck ball lands in the world (MODEL §3): the first fall through the table plane
// z = 0, passing the net plane y = 0 (rising) on the way unless the net stops it. What the
// planner's compensation predicts (planner::predict_world) and what the world executes
// (world::execute_strike) alike, on one integration: the table's crossing is searched on from
// the net plane's, where a second flight from there would start its steps small again.
#pragma once

#include <optional>

#include "engine/physics/plane.hpp"
#include "engine/physics/types.hpp"
#include "engine/physics/world_flight.hpp"

namespace pingpong::physics {

struct NetLanding {
  bool hits_net = false;            // met the net plane inside the net (|x|, 0 ≤ z ≤ its top)
  std::optional<Crossing> landing;  // the fall through z = 0, in the flight's time; none when
                                    // the net stopped it or it falls later than t_end
};

NetLanding land_over_net(const WorldFlight& flight, const TableParams& table, double t_end);

}  // namespace pingpong::physics
