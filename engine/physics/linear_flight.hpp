// The planner's flight model in closed form (MODEL §2): no time stepping.
//
// dv/dt = M v + b with M = −Kv·I + km·[ω]×, b = (0, 0, −g), ω constant in flight.
// M is normal; on the spin axis it acts as −Kv, on the plane ⟂ ω as the complex number
// λ = −Kv + i·km·|ω| (multiplying by i is ω̂ × ·). Every matrix function f(M) applied to a
// vector therefore splits into one real and one complex scalar function, evaluated exactly.
//
// The hot path (issue 17): the same solution as its Taylor series about t = 0,
//   x(t) = x0 + v0·t + Σ_{k=2..n} M^{k−2}(M v0 + b)·t^k/k!,
// with its coefficients computed once per flight, is a polynomial of degree n = 16 in t: no exp,
// no sincos, 16 multiply-adds per coordinate. M is normal, so ‖M^j‖₂ = ‖M‖₂^j and the dropped
// terms are bounded in closed form: with s = ‖M‖·|t| and A = |M v0 + b|,
//   |Δx| ≤ 2·(A/‖M‖²)·s^{n+1}/(n+1)!,   |Δv| ≤ 2·(A/‖M‖)·s^n/n!   (s ≤ (n+1)/2).
// The series is used for |t| ≤ series_horizon(), where those bounds are ≤ 1e-12 m and 1e-11 m/s;
// beyond it, the closed form. Both answer the same ODE; they differ by rounding within that bound.
#pragma once

#include <optional>
#include <span>

#include "engine/physics/plane.hpp"
#include "engine/physics/types.hpp"

namespace pingpong::physics {

class LinearFlight {
 public:
  LinearFlight(const LinearFlightParams& params, const BallState& initial);

  const BallState& initial() const { return initial_; }
  const LinearFlightParams& params() const { return params_; }

  // The state `t` seconds after the initial one (t ≥ 0; negative t extrapolates backwards).
  BallState state_at(double t) const;
  Vec3 position_at(double t) const;
  void kinematics_at(double t, Vec3* position, Vec3* velocity) const;
  // dv/dt for a ball moving at `velocity` with this flight's spin.
  Vec3 acceleration(const Vec3& velocity) const;
  // kinematics_at by the closed form alone (the series' reference in tests and benchmarks).
  void closed_form_kinematics_at(double t, Vec3* position, Vec3* velocity) const;
  // |t| up to which kinematics_at evaluates the Taylor polynomial (+∞ when it is exact: no drag
  // and no spin, or no acceleration at all).
  double series_horizon() const;
  // The flight's tangent: the first-order change of the position (and, when dv is not null, of
  // the velocity) at t when the initial position moves by dx0, the initial velocity by dv0 and
  // the spin by dspin: the derivative of the solution along that direction, not a finite
  // difference. Summed on the Taylor series,
  //   δx(t) = δx0 + δv0·t + Σ_{k=2..n} δd_k·t^k/k!,  δd_2 = M δv0 + δM v0,
  //   δd_{k+1} = M δd_k + δM d_k,  δM u = km·δω × u,
  // with the d_k of the flight's own series. Its dropped terms are bounded in closed form
  // (‖δd_k‖ ≤ ‖M‖^(k−2)|δd_2| + (k−2)·‖M‖^(k−3)·‖δM‖·A): the sum stops at the first degree whose
  // tail is within kTangentTolerance of the change's scale (|δx0| + |t|·|δv0| + t²/2·|δd_2|, and
  // for the velocity |δv0| + |t|·|δd_2|). Where s = ‖M‖·|t| is over kTangentPieceS the flight is
  // cut into 2 or 4 equal legs (as many as bring s under it, at most kMaxTangentPieces), each
  // leg's tangent started from the last one's change of position and velocity, about this
  // flight's state at the cut (the derivative of a composition: the same ODE flown on). False if
  // degree n is not enough for a leg (a heavily spun ball flown for seconds).
  bool tangent_at(double t, const Vec3& dx0, const Vec3& dv0, const Vec3& dspin, Vec3* dx,
                  Vec3* dv = nullptr) const;
  // The tangents of the first `count` (≤ kMaxTangents) columns at once: column j of dx0, dv0,
  // dspin is one direction, column j of *dx its position's change (and of *dv, when not null,
  // its velocity's; unused columns are zero).
  // One loop over the degrees for all of them, the flight's terms shared; each column's sum
  // stops at its own degree, so column j is tangent_at's answer for it, bit for bit. False when
  // degree n is not enough for one of them.
  static constexpr int kMaxTangents = 6;
  using Tangents = Eigen::Matrix<double, 3, kMaxTangents>;
  bool tangents_at(double t, int count, const Tangents& dx0, const Tangents& dv0,
                   const Tangents& dspin, Tangents* dx, Tangents* dv = nullptr) const;
  static constexpr double kTangentPieceS = 1.25;
  static constexpr int kMaxTangentPieces = 4;
  static constexpr int kSeriesDegree = 16;
  static constexpr double kSeriesPositionTolerance = 1e-12;  // [m]
  static constexpr double kSeriesVelocityTolerance = 1e-11;  // [m/s]
  static constexpr double kTangentTolerance = 1e-10;          // relative

  // The first time in (t_begin, t_end] at which the ball crosses `plane` in its direction,
  // to 1e-9 s or better. Conservative advancement on a rigorous bound of the coordinate's
  // second derivative: it cannot step over a crossing, however brief. `evaluations`, when not
  // null, is set to the number of evaluations of the coordinate the solve made (for tests and
  // benchmarks).
  std::optional<double> first_crossing(const Plane& plane, double t_begin, double t_end,
                                       int* evaluations = nullptr) const;

  // The earliest crossing of any of `planes` in (0, t_end].
  std::optional<Crossing> first_event(std::span<const Plane> planes, double t_end) const;

 private:
  // f(t) = sign·(position[axis](t) − level) and its derivative.
  void signed_distance(int axis, double level, double sign, double t, double* f, double* df) const;
  // One coordinate of position and velocity at t (the root finders' inner loop).
  void axis_kinematics(int axis, double t, double* position, double* velocity) const;
  void closed_form_axis(int axis, double t, double* position, double* velocity) const;
  void build_series();
  // One leg's tangent by this flight's own series (false where degree n is not enough).
  bool series_tangent(double t, const Vec3& dx0, const Vec3& dv0, const Vec3& dspin, Vec3* dx,
                      Vec3* dv) const;
  bool series_tangents(double t, int count, const Tangents& dx0, const Tangents& dv0,
                       const Tangents& dspin, Tangents* dx, Tangents* dv) const;
  // The legs tangent_at and tangents_at cut a flight of `t` seconds into (1, 2 or 4).
  int tangent_pieces(double t) const;
  bool series_covers(double t) const;
  // A bound on |v| over [t0, t1].
  double speed_bound(double t0, double t1) const;
  // f_begin, df_begin: f and f' at t_begin, as signed_distance gives them (the caller has them).
  // `evaluations`, when not null, has the evaluations made added to it.
  std::optional<double> first_root(int axis, double level, double sign, double t_begin,
                                   double t_end, double f_begin, double df_begin,
                                   int* evaluations) const;

  LinearFlightParams params_;
  BallState initial_;
  double omega_ = 0.0;   // km·|ω| [rad/s]
  double norm_m_ = 0.0;  // ‖M‖₂ = √(Kv² + omega_²)
  double speed0_ = 0.0;  // |v0|
  Vec3 axis_ = Vec3::UnitZ();  // ω̂ (any unit vector when ω = 0)
  // v0 and b split along ω̂, in the plane ⟂ ω̂, and that plane rotated by +90° about ω̂.
  Vec3 v_par_, v_perp_, v_cross_;
  Vec3 b_par_, b_perp_, b_cross_;
  // The Taylor polynomial per axis: position coefficients of t^0 … t^n, velocity of t^0 … t^(n−1).
  double series_position_[3][kSeriesDegree + 1];  // written by build_series
  double series_velocity_[3][kSeriesDegree];
  bool series_exact_ = false;
  double series_k_velocity_ = 0.0, series_k_position_ = 0.0;  // thresholds on s^n, s^(n+1)
  double accel0_ = 0.0;  // A = |M v0 + b|
};

}  // namespace pingpong::physics
