#include "engine/physics/landing.hpp"

#include <array>
#include <cmath>

namespace pingpong::physics {

NetLanding land_over_net(const WorldFlight& flight, const TableParams& table, double t_end) {
  NetLanding out;
  const std::array<Plane, 2> planes{Plane::table(), Plane{1, 0.0, Plane::kRising}};
  auto hit = flight.first_event(planes, t_end);
  if (hit && hit->plane == 1) {
    const Vec3& q = hit->state.position;
    if (table.in_net(q.x(), q.z())) {
      out.hits_net = true;
      return out;
    }
    // Past the net: the table's plane alone from here (the net plane, just crossed, is not
    // armed again), on the same integration.
    const std::array<Gap, 1> surface{plane_gap(Plane::table(), hit->state)};
    hit = flight.first_fall(surface, hit->time, t_end);
  }
  out.landing = hit;
  return out;
}

}  // namespace pingpong::physics
