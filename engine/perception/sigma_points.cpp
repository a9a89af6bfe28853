#include "engine/perception/sigma_points.hpp"

namespace pingpong::perception {
namespace {

using Points = Eigen::Array<double, kSigmaPoints, 1>;  // one coordinate of every point

// The acceleration of every point, as the filter's single-point dynamics computes it:
// (−kd·|v|)·v + km·(ω × v), then − g on z.
struct Acceleration {
  Points x, y, z;
};

Acceleration acceleration(const physics::WorldFlightParams& f, const Points& vx, const Points& vy,
                          const Points& vz, const Points& wx, const Points& wy, const Points& wz) {
  const Points drag = -f.kd * (vx * vx + vy * vy + vz * vz).sqrt();
  Acceleration a;
  a.x = drag * vx + f.km * (wy * vz - wz * vy);
  a.y = drag * vy + f.km * (wz * vx - wx * vz);
  a.z = drag * vz + f.km * (wx * vy - wy * vx) + (-f.g);
  return a;
}

}  // namespace

void fly_sigma_points(const physics::WorldFlightParams& f, std::array<Vec9, kSigmaPoints>& points,
                      int steps, double h) {
  std::array<Points, 9> c;  // c[i](j): coordinate i of point j
  for (int j = 0; j < kSigmaPoints; ++j) {
    for (int i = 0; i < 9; ++i)
      c[static_cast<std::size_t>(i)](j) = points[static_cast<std::size_t>(j)][i];
  }
  Points &px = c[0], &py = c[1], &pz = c[2], &vx = c[3], &vy = c[4], &vz = c[5];
  const Points &wx = c[6], &wy = c[7], &wz = c[8];
  const double half = 0.5 * h, sixth = h / 6.0;
  for (int k = 0; k < steps; ++k) {
    // k1 = (v, a(v)); x2 = x + (h/2)·k1; k2 = (v2, a(v2)); x3 = x + (h/2)·k2; x4 = x + h·k3.
    const Acceleration a1 = acceleration(f, vx, vy, vz, wx, wy, wz);
    const Points v2x = vx + half * a1.x, v2y = vy + half * a1.y, v2z = vz + half * a1.z;
    const Acceleration a2 = acceleration(f, v2x, v2y, v2z, wx, wy, wz);
    const Points v3x = vx + half * a2.x, v3y = vy + half * a2.y, v3z = vz + half * a2.z;
    const Acceleration a3 = acceleration(f, v3x, v3y, v3z, wx, wy, wz);
    const Points v4x = vx + h * a3.x, v4y = vy + h * a3.y, v4z = vz + h * a3.z;
    const Acceleration a4 = acceleration(f, v4x, v4y, v4z, wx, wy, wz);
    // x += (h/6)·(k1 + 2·k2 + 2·k3 + k4), the sum taken left to right.
    px += sixth * (((vx + 2.0 * v2x) + 2.0 * v3x) + v4x);
    py += sixth * (((vy + 2.0 * v2y) + 2.0 * v3y) + v4y);
    pz += sixth * (((vz + 2.0 * v2z) + 2.0 * v3z) + v4z);
    vx += sixth * (((a1.x + 2.0 * a2.x) + 2.0 * a3.x) + a4.x);
    vy += sixth * (((a1.y + 2.0 * a2.y) + 2.0 * a3.y) + a4.y);
    vz += sixth * (((a1.z + 2.0 * a2.z) + 2.0 * a3.z) + a4.z);
  }
  for (int j = 0; j < kSigmaPoints; ++j) {
    for (int i = 0; i < 6; ++i)
      points[static_cast<std::size_t>(j)][i] = c[static_cast<std::size_t>(i)](j);
  }
}

}  // namespace pingpong::perception
