// Value types and parameter structs of the physics engine (MODEL.md §1–5).
// Every default below is MODEL.md's; every field is in SI units.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace pingpong::physics {

using Vec3 = Eigen::Vector3d;

// A ball's state: position of its centre [m], velocity [m/s], spin [rad/s].
struct BallState {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 spin = Vec3::Zero();
};

inline constexpr double kGravity = 9.81;  // [m/s²]

// The planner's linear flight model (MODEL §2): dv/dt = −Kv·v + km·(ω × v) − g·ẑ.
struct LinearFlightParams {
  double kv = 0.7;        // linear drag [1/s] ("velocity halves in each second")
  double km = 0.008;      // Magnus coefficient [dimensionless]
  double g = kGravity;    // gravity [m/s²]
  bool operator==(const LinearFlightParams&) const = default;
};

// The world's flight model (MODEL §3): dv/dt = −kd·|v|·v + km·(ω × v) − g·ẑ, integrated by
// Dormand–Prince 5(4) with error control and dense output (world_flight.hpp), or by the fixed-step
// RK4 the benchmarks keep as the reference.
struct WorldFlightParams {
  enum class Integrator { kAdaptive, kRk4 };
  double kd = 0.13;       // quadratic drag [1/m] (Cd ≈ 0.47, ρ = 1.18 kg/m³)
  double km = 0.008;      // Magnus coefficient [dimensionless]
  double g = kGravity;    // gravity [m/s²]
  Integrator integrator = Integrator::kAdaptive;
  // kAdaptive: the error allowed per step, absolute [m, m/s] and relative alike, and the
  // longest step [s]. Measured (world_flight_test's tight-reference tests, eight flights over
  // 1.5 s against the same integrator at 1e-12): states within 2e-8 m and 1.3e-7 m/s, events
  // within 2e-8 m and 4e-8 s, in 57 % of the steps 1e-9 and 20 ms took (docs/speed.md). The
  // longest step keeps a gap's rate changing sign at most once a step, which the graze
  // detection of first_fall assumes; at 1e-8 the error control rarely reaches it.
  double tolerance = 1e-8;
  double max_step = 0.05;
  double step = 1e-3;     // kRk4: the fixed step [s]
  double event_tolerance = 1e-7;  // events located to within this time [s]
  bool operator==(const WorldFlightParams&) const = default;
};

// Contact of the ball with a plane (MODEL §4), shared by racket and table.
struct ContactParams {
  double restitution = 0.8;   // e, normal coefficient of restitution [-]
  double friction = 0.2;      // μ, Coulomb friction coefficient [-]
  double ball_radius = 0.02;  // r [m]
  bool rolling_cap = true;    // cap the tangential impulse at (2/5)|slip|: the ball leaves rolling
  bool operator==(const ContactParams&) const = default;
};

inline constexpr ContactParams kRacketContact{0.8, 0.2, 0.02, true};
inline constexpr ContactParams kTableContact{0.90, 0.25, 0.02, true};

// The table (MODEL §1, §5). Origin at the centre of the playing surface, z up, robot at y < 0.
struct TableParams {
  double length = 2.74;         // along y [m]
  double width = 1.525;         // along x [m]
  double net_height = 0.1525;   // top of the net above the surface [m]
  double net_half_span = 0.9125;  // the net spans |x| ≤ this [m]
  double floor_z = -0.76;       // the floor [m]

  double half_length() const { return 0.5 * length; }
  double half_width() const { return 0.5 * width; }
  // On the playing surface's footprint (edges count).
  bool on_table(double x, double y) const {
    return x >= -half_width() && x <= half_width() && y >= -half_length() && y <= half_length();
  }
  bool on_opponent_half(double x, double y) const { return on_table(x, y) && y > 0.0; }
  // A ball crossing the net's plane (y = 0) at (x, z) meets the net: within its span, between
  // the surface and its top (edges count).
  bool in_net(double x, double z) const {
    return std::abs(x) <= net_half_span && z <= net_height && z >= 0.0;
  }

  bool operator==(const TableParams&) const = default;
};

// Which half of the table a point lies over.
enum class Side { kRobot, kOpponent };
inline Side side_of(double y) { return y > 0.0 ? Side::kOpponent : Side::kRobot; }

// Ball constants (MODEL §1): a thin spherical shell.
inline constexpr double kBallRadius = 0.02;   // [m]
inline constexpr double kBallMass = 0.0027;   // [kg]

}  // namespace pingpong::physics
