#include "engine/physics/linear_flight.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>

namespace pingpong::physics {
namespace {

using Complex = std::complex<double>;

// φ1(x) = (eˣ − 1)/x and φ2(x) = (eˣ − 1 − x)/x² for x = σ + iθ (σ = −Kv·t, θ = km|ω|·t),
// given eˣ. Near 0 the closed forms cancel, so there a Taylor series is used instead:
// φ1 = Σ xᵏ/(k+1)!, φ2 = Σ xᵏ/(k+2)!; 12 terms leave < 1e-17 at |x| ≤ 0.2, and above 0.2
// the closed form's relative rounding error is below 1e-15.
constexpr double kSeriesRadius2 = 0.04;  // |x|² below which the series is used
constexpr int kSeriesTerms = 12;

// The series' coefficients, highest order last: 1/(k+1)! for φ1 and 1/(k+2)! for φ2.
struct SeriesCoefficients {
  double phi1[kSeriesTerms];
  double phi2[kSeriesTerms];
};
constexpr SeriesCoefficients series_coefficients() {
  SeriesCoefficients c{};
  double f1 = 1.0, f2 = 0.5;  // 1/1!, 1/2!
  for (int k = 0; k < kSeriesTerms; ++k) {
    c.phi1[k] = f1;
    c.phi2[k] = f2;
    f1 /= double(k + 2);
    f2 /= double(k + 3);
  }
  return c;
}
constexpr SeriesCoefficients kSeries = series_coefficients();

// k! and 1/k! for the Taylor polynomial (exact in double up to 18!).
struct Factorials {
  double value[LinearFlight::kSeriesDegree + 2];
  double inverse[LinearFlight::kSeriesDegree + 2];
};
constexpr Factorials factorials() {
  Factorials f{};
  f.value[0] = 1.0;
  for (int k = 1; k <= LinearFlight::kSeriesDegree + 1; ++k) f.value[k] = f.value[k - 1] * k;
  for (int k = 0; k <= LinearFlight::kSeriesDegree + 1; ++k) f.inverse[k] = 1.0 / f.value[k];
  return f;
}
constexpr Factorials kFactorials = factorials();
constexpr const double* kFactorial = kFactorials.value;
constexpr const double* kInverseFactorial = kFactorials.inverse;

// 1/k for k = 1 … n + 2.
struct Inverses {
  double value[LinearFlight::kSeriesDegree + 3];
};
constexpr Inverses inverses() {
  Inverses v{};
  for (int k = 1; k <= LinearFlight::kSeriesDegree + 2; ++k) v.value[k] = 1.0 / k;
  return v;
}
constexpr Inverses kInverses = inverses();
constexpr const double* kInverseInteger = kInverses.value;

// The arithmetic is written out on real and imaginary parts (Horner's scheme for the series):
// std::complex's operator* checks every product for NaNs, and this is the planner's innermost
// loop (two root solves per cost evaluation call it dozens of times).
inline void phi_complex(Complex x, Complex exp_x, Complex* phi1, Complex* phi2) {
  const double xr = x.real(), xi = x.imag();
  const double r2 = xr * xr + xi * xi;
  if (r2 < kSeriesRadius2) {
    double a_r = kSeries.phi1[kSeriesTerms - 1], a_i = 0.0;
    double b_r = kSeries.phi2[kSeriesTerms - 1], b_i = 0.0;
    for (int k = kSeriesTerms - 2; k >= 0; --k) {
      const double na_r = a_r * xr - a_i * xi + kSeries.phi1[k];
      a_i = a_r * xi + a_i * xr;
      a_r = na_r;
      const double nb_r = b_r * xr - b_i * xi + kSeries.phi2[k];
      b_i = b_r * xi + b_i * xr;
      b_r = nb_r;
    }
    *phi1 = Complex(a_r, a_i);
    *phi2 = Complex(b_r, b_i);
    return;
  }
  // 1/x = conj(x)/|x|², without a complex division.
  const double inv_r = xr / r2, inv_i = -xi / r2;
  const double e1_r = exp_x.real() - 1.0, e1_i = exp_x.imag();  // eˣ − 1
  const double p1_r = e1_r * inv_r - e1_i * inv_i, p1_i = e1_r * inv_i + e1_i * inv_r;
  const double e2_r = e1_r - xr, e2_i = e1_i - xi;              // eˣ − 1 − x
  const double q_r = e2_r * inv_r - e2_i * inv_i, q_i = e2_r * inv_i + e2_i * inv_r;
  *phi1 = Complex(p1_r, p1_i);
  *phi2 = Complex(q_r * inv_r - q_i * inv_i, q_r * inv_i + q_i * inv_r);
}

inline void phi_real(double x, double exp_x, double* phi1, double* phi2) {
  if (x * x < kSeriesRadius2) {
    double a = kSeries.phi1[kSeriesTerms - 1], b = kSeries.phi2[kSeriesTerms - 1];
    for (int k = kSeriesTerms - 2; k >= 0; --k) {
      a = a * x + kSeries.phi1[k];
      b = b * x + kSeries.phi2[k];
    }
    *phi1 = a;
    *phi2 = b;
    return;
  }
  *phi1 = (exp_x - 1.0) / x;
  *phi2 = (exp_x - 1.0 - x) / (x * x);
}

}  // namespace

LinearFlight::LinearFlight(const LinearFlightParams& params, const BallState& initial)
    : params_(params), initial_(initial) {
  const double spin = initial.spin.norm();
  if (spin > 0.0) axis_ = initial.spin / spin;
  omega_ = params.km * spin;
  norm_m_ = std::sqrt(params.kv * params.kv + omega_ * omega_);
  speed0_ = initial.velocity.norm();
  auto split = [this](const Vec3& a, Vec3* par, Vec3* perp, Vec3* cross) {
    *par = axis_ * axis_.dot(a);
    *perp = a - *par;
    *cross = axis_.cross(a);
  };
  split(initial.velocity, &v_par_, &v_perp_, &v_cross_);
  split(Vec3(0.0, 0.0, -params.g), &b_par_, &b_perp_, &b_cross_);
  build_series();
}

void LinearFlight::build_series() {
  constexpr int n = kSeriesDegree;
  const Vec3 km_spin = params_.km * initial_.spin;
  const Vec3& v0 = initial_.velocity;
  // d_k: the k-th derivative of the position at t = 0. d_2 = M v0 + b, d_{k+1} = M d_k.
  Vec3 d = -params_.kv * v0 + km_spin.cross(v0) + Vec3(0.0, 0.0, -params_.g);
  const double a_norm = d.norm();
  accel0_ = a_norm;
  for (int axis = 0; axis < 3; ++axis) {
    series_position_[axis][0] = initial_.position[axis];
    series_position_[axis][1] = v0[axis];
    series_velocity_[axis][0] = v0[axis];
  }
  // Two chains, d_{k+2} = M² d_k from d_2 and d_3, so that each product waits on the one two
  // coefficients back (the single chain d_{k+1} = M d_k was most of a flight's construction).
  // The velocity's coefficient of t^(k−1) is k·d_k/k! = d_k/(k−1)!.
  const double kv = params_.kv;
  Eigen::Matrix3d m_matrix;
  m_matrix << -kv, -km_spin.z(), km_spin.y(),  //
      km_spin.z(), -kv, -km_spin.x(),          //
      -km_spin.y(), km_spin.x(), -kv;
  const Eigen::Matrix3d m2 = m_matrix * m_matrix;
  Vec3 even = d, odd = m_matrix * d;  // d_2, d_3
  for (int k = 2; k <= n; k += 2) {
    for (int axis = 0; axis < 3; ++axis) {
      series_position_[axis][k] = even[axis] * kInverseFactorial[k];
      series_velocity_[axis][k - 1] = even[axis] * kInverseFactorial[k - 1];
    }
    if (k + 1 <= n) {
      for (int axis = 0; axis < 3; ++axis) {
        series_position_[axis][k + 1] = odd[axis] * kInverseFactorial[k + 1];
        series_velocity_[axis][k] = odd[axis] * kInverseFactorial[k];
      }
    }
    even = m2 * even;
    odd = m2 * odd;
  }
  // The remainder bounds (see the header) as thresholds on s = ‖M‖·|t|: the series is used
  // when s^n ≤ K_v, s^(n+1) ≤ K_p and s ≤ (n+1)/2 (checked per evaluation: no pow here).
  const double m = norm_m_;
  if (!(m > 0.0) || !(a_norm > 0.0)) {
    series_exact_ = true;  // M = 0 or M v0 + b = 0: the polynomial is the solution
    return;
  }
  series_k_velocity_ = 0.5 * kSeriesVelocityTolerance * m * kFactorial[n] / a_norm;
  series_k_position_ = 0.5 * kSeriesPositionTolerance * m * m * kFactorial[n + 1] / a_norm;
}

bool LinearFlight::series_covers(double t) const {
  if (series_exact_) return true;
  const double s = norm_m_ * std::abs(t);
  const double s2 = s * s, s4 = s2 * s2, s8 = s4 * s4, s16 = s8 * s8;
  static_assert(kSeriesDegree == 16, "series_covers computes s^16 and s^17");
  return s16 <= series_k_velocity_ && s16 * s <= series_k_position_ &&
         s <= 0.5 * (kSeriesDegree + 1);
}

namespace {

// The tangent series (LinearFlight::tangent_at) for C directions at once, in rows of C so that
// the loop over the directions vectorizes. Direction j's sum stops at the first degree where its
// own tail bound holds: later terms are still computed for it but added times 0, which leaves
// its sum bit for bit what it alone would have summed.
template <int C>
bool tangent_series(double t, int count, const double norm_m, const double accel0,
                    const double kv, const Vec3& km_spin, const Vec3& v0,
                    const double (&series)[3][LinearFlight::kSeriesDegree + 1],
                    const double (&dx0)[3][C], const double (&dv0)[3][C],
                    const double (&km_dspin)[3][C], double (&dx)[3][C], double (&dv)[3][C],
                    bool want_dv) {
  constexpr int n = LinearFlight::kSeriesDegree;
  constexpr double tol = LinearFlight::kTangentTolerance;
  const double at = std::abs(t), s = norm_m * at;
  double e[3][C], sum[3][C], vsum[3][C];
  double dd2_norm[C], forcing[C], allowed_x[C], allowed_v[C], live[C];
  for (int j = 0; j < C; ++j) {
    const Vec3 w(dv0[0][j], dv0[1][j], dv0[2][j]);
    const Vec3 d(km_dspin[0][j], km_dspin[1][j], km_dspin[2][j]);
    const Vec3 dd2 = -kv * w + km_spin.cross(w) + d.cross(v0);
    const Vec3 x0(dx0[0][j], dx0[1][j], dx0[2][j]);
    dd2_norm[j] = dd2.norm();
    forcing[j] = d.norm() * accel0;
    allowed_x[j] = tol * (x0.norm() + at * w.norm() + 0.5 * at * at * dd2_norm[j]);
    allowed_v[j] = tol * (w.norm() + at * dd2_norm[j]) * at;
    const Vec3 e0 = (0.5 * t * t) * dd2;
    const Vec3 sum0 = x0 + t * w + e0;
    for (int i = 0; i < 3; ++i) {
      e[i][j] = e0[i];
      sum[i][j] = sum0[i];
      vsum[i][j] = 2.0 * e0[i];
    }
    live[j] = j < count ? 1.0 : 0.0;
  }
  double p1 = norm_m * at * at * at / 6.0;  // m^(N−1)·|t|^(N+1)/(N+1)! at N = 2
  double p2 = at * at * at / 6.0;            // m^(N−2)·|t|^(N+1)/(N+1)!
  double tk = t * t;
  for (int N = 2;; ++N) {
    if (N >= 3 && 3.0 * s <= N + 2) {
      bool any = false;
      for (int j = 0; j < C; ++j) {
        const double tail = 3.0 * (p1 * dd2_norm[j] + (N - 1) * p2 * forcing[j]);
        if (tail <= allowed_x[j] && (!want_dv || tail * (N + 1) <= allowed_v[j])) live[j] = 0.0;
        any = any || live[j] != 0.0;
      }
      if (!any) break;
    }
    if (N == n) return false;
    const double ax = series[0][N] * tk, ay = series[1][N] * tk, az = series[2][N] * tk;
    // t/(N+1) as a product: a division here would sit on the loop's dependency chain.
    const double c = t * kInverseInteger[N + 1];
    const double weight = double(N + 1);
    for (int j = 0; j < C; ++j) {
      // e ← c·(−Kv·e + km·ω × e + km·δω × a), as tangent_at's Eigen expression evaluates it.
      const double ex = e[0][j], ey = e[1][j], ez = e[2][j];
      const double nx = c * ((-kv * ex + (km_spin.y() * ez - km_spin.z() * ey)) +
                             (km_dspin[1][j] * az - km_dspin[2][j] * ay));
      const double ny = c * ((-kv * ey + (km_spin.z() * ex - km_spin.x() * ez)) +
                             (km_dspin[2][j] * ax - km_dspin[0][j] * az));
      const double nz = c * ((-kv * ez + (km_spin.x() * ey - km_spin.y() * ex)) +
                             (km_dspin[0][j] * ay - km_dspin[1][j] * ax));
      e[0][j] = nx;
      e[1][j] = ny;
      e[2][j] = nz;
      sum[0][j] += live[j] * nx;
      sum[1][j] += live[j] * ny;
      sum[2][j] += live[j] * nz;
      vsum[0][j] += live[j] * (weight * nx);
      vsum[1][j] += live[j] * (weight * ny);
      vsum[2][j] += live[j] * (weight * nz);
    }
    tk *= t;
    p1 *= s * kInverseInteger[N + 2];
    p2 *= s * kInverseInteger[N + 2];
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < C; ++j) {
      dx[i][j] = sum[i][j];
      dv[i][j] = t != 0.0 ? dv0[i][j] + vsum[i][j] / t : dv0[i][j];
    }
  }
  return true;
}

}  // namespace

int LinearFlight::tangent_pieces(double t) const {
  const double s = norm_m_ * std::abs(t);
  int pieces = 1;
  while (pieces < kMaxTangentPieces && s > kTangentPieceS * pieces) pieces *= 2;
  return pieces;
}

namespace {

// A tangent over `pieces` equal legs of `flight`: leg k flies from the flight's state at its
// start (a flight of its own) and starts from the change the legs before it left. `series` is
// one leg's tangent by its own series; M is Vec3 (one direction) or Tangents (several).
template <class M, class Series>
bool tangent_in_pieces(const LinearFlight& flight, const LinearFlightParams& params, int pieces,
                       double t, const M& dx0, const M& dv0, const M& dspin, M* dx, M* dv,
                       const Series& series) {
  const double leg = t / pieces;
  M x = dx0, v = dv0;
  std::optional<LinearFlight> from;
  for (int k = 0; k + 1 < pieces; ++k) {
    M nx, nv;
    if (!series(k == 0 ? flight : *from, leg, x, v, dspin, &nx, &nv)) return false;
    x = nx;
    v = nv;
    from.emplace(params, flight.state_at(leg * (k + 1)));
  }
  return series(pieces == 1 ? flight : *from, t - leg * (pieces - 1), x, v, dspin, dx, dv);
}

}  // namespace

bool LinearFlight::tangent_at(double t, const Vec3& dx0, const Vec3& dv0, const Vec3& dspin,
                              Vec3* dx, Vec3* dv) const {
  const int pieces = tangent_pieces(t);
  if (pieces == 1) return series_tangent(t, dx0, dv0, dspin, dx, dv);
  return tangent_in_pieces(
      *this, params_, pieces, t, dx0, dv0, dspin, dx, dv,
      [](const LinearFlight& leg, double h, const Vec3& x0, const Vec3& v0, const Vec3& w, Vec3* x,
         Vec3* v) { return leg.series_tangent(h, x0, v0, w, x, v); });
}

bool LinearFlight::tangents_at(double t, int count, const Tangents& dx0, const Tangents& dv0,
                               const Tangents& dspin, Tangents* dx, Tangents* dv) const {
  const int pieces = tangent_pieces(t);
  if (pieces == 1) return series_tangents(t, count, dx0, dv0, dspin, dx, dv);
  return tangent_in_pieces(
      *this, params_, pieces, t, dx0, dv0, dspin, dx, dv,
      [count](const LinearFlight& leg, double h, const Tangents& x0, const Tangents& v0,
              const Tangents& w, Tangents* x,
              Tangents* v) { return leg.series_tangents(h, count, x0, v0, w, x, v); });
}

bool LinearFlight::series_tangent(double t, const Vec3& dx0, const Vec3& dv0, const Vec3& dspin,
                                  Vec3* dx, Vec3* dv) const {
  double x0[3][1], w0[3][1], d[3][1], x[3][1], v[3][1];
  for (int i = 0; i < 3; ++i) {
    x0[i][0] = dx0[i];
    w0[i][0] = dv0[i];
    d[i][0] = params_.km * dspin[i];
  }
  if (!tangent_series<1>(t, 1, norm_m_, accel0_, params_.kv, params_.km * initial_.spin,
                         initial_.velocity, series_position_, x0, w0, d, x, v, dv != nullptr)) {
    return false;
  }
  *dx = Vec3(x[0][0], x[1][0], x[2][0]);
  if (dv != nullptr) *dv = Vec3(v[0][0], v[1][0], v[2][0]);
  return true;
}

bool LinearFlight::series_tangents(double t, int count, const Tangents& dx0, const Tangents& dv0,
                                   const Tangents& dspin, Tangents* dx, Tangents* dv) const {
  constexpr int C = kMaxTangents;
  double x0[3][C], w0[3][C], d[3][C], x[3][C], v[3][C];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < C; ++j) {
      x0[i][j] = dx0(i, j);
      w0[i][j] = dv0(i, j);
      d[i][j] = params_.km * dspin(i, j);
    }
  }
  if (!tangent_series<C>(t, std::clamp(count, 0, C), norm_m_, accel0_, params_.kv,
                         params_.km * initial_.spin, initial_.velocity, series_position_, x0, w0,
                         d, x, v, dv != nullptr)) {
    return false;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < C; ++j) {
      (*dx)(i, j) = x[i][j];
      if (dv != nullptr) (*dv)(i, j) = v[i][j];
    }
  }
  return true;
}

double LinearFlight::series_horizon() const {
  if (series_exact_) return std::numeric_limits<double>::infinity();
  constexpr int n = kSeriesDegree;
  const double s = std::min({std::pow(series_k_velocity_, 1.0 / n),
                             std::pow(series_k_position_, 1.0 / (n + 1)), 0.5 * (n + 1)});
  return s / norm_m_;
}

namespace {

// The scalar functions of Mt that the closed form needs at time t. Along ω̂: the real eigenvalue
// σ = −Kv. In the plane ⟂ ω̂: λ = −Kv + i·omega, and e^{λt} = e^{σt}(cos θ + i sin θ): one exp
// and one sincos per call. e^{Mt}, M⁻¹(e^{Mt} − I) = t·φ1(Mt), M⁻²(e^{Mt} − I − Mt) = t²·φ2(Mt).
struct PhiValues {
  double e_r, p1_r, p2_r;  // real: e^{σt}, φ1(σt), φ2(σt)
  Complex e_c, p1_c, p2_c; // complex: e^{λt}, φ1(λt), φ2(λt)
};

inline PhiValues phi_values(double kv, double omega, double t) {
  PhiValues f;
  const double sigma_t = -kv * t;
  const double theta = omega * t;
  f.e_r = std::exp(sigma_t);
  f.e_c = Complex(f.e_r * std::cos(theta), f.e_r * std::sin(theta));
  phi_real(sigma_t, f.e_r, &f.p1_r, &f.p2_r);
  phi_complex(Complex(sigma_t, theta), f.e_c, &f.p1_c, &f.p2_c);
  return f;
}

}  // namespace

namespace {

// c[0] + c[1]·t + … + c[N−1]·t^(N−1) by Estrin's scheme: pairs c[2j] + c[2j+1]·t, then pairs
// of those with t², t⁴, t⁸, so the longest chain is log₂ N multiply-adds instead of Horner's N/2
// in two chains (the root finders evaluate one coordinate at a time and wait on each answer).
template <int N>
inline double polynomial(const double* c, double t) {
  static_assert(N == 16 || N == 17, "written out for the series' degrees 15 and 16");
  const double t2 = t * t, t4 = t2 * t2, t8 = t4 * t4;
  double q[8];
  for (int j = 0; j < 8; ++j) q[j] = c[2 * j] + c[2 * j + 1] * t;
  const double r0 = q[0] + q[1] * t2, r1 = q[2] + q[3] * t2;
  const double r2 = q[4] + q[5] * t2, r3 = q[6] + q[7] * t2;
  const double s0 = r0 + r1 * t4, s1 = r2 + r3 * t4;
  const double p = s0 + s1 * t8;
  if constexpr (N == 17) return p + c[16] * (t8 * t8);
  return p;
}

}  // namespace

void LinearFlight::kinematics_at(double t, Vec3* position, Vec3* velocity) const {
  if (series_covers(t)) {
    for (int axis = 0; axis < 3; ++axis) {
      if (position != nullptr) {
        (*position)[axis] = polynomial<kSeriesDegree + 1>(series_position_[axis], t);
      }
      if (velocity != nullptr) {
        (*velocity)[axis] = polynomial<kSeriesDegree>(series_velocity_[axis], t);
      }
    }
    return;
  }
  closed_form_kinematics_at(t, position, velocity);
}

void LinearFlight::closed_form_kinematics_at(double t, Vec3* position, Vec3* velocity) const {
  const PhiValues f = phi_values(params_.kv, omega_, t);
  if (velocity != nullptr) {
    *velocity = f.e_r * v_par_ + f.e_c.real() * v_perp_ + f.e_c.imag() * v_cross_ +
                t * (f.p1_r * b_par_ + f.p1_c.real() * b_perp_ + f.p1_c.imag() * b_cross_);
  }
  if (position != nullptr) {
    *position = initial_.position +
                t * (f.p1_r * v_par_ + f.p1_c.real() * v_perp_ + f.p1_c.imag() * v_cross_) +
                t * t * (f.p2_r * b_par_ + f.p2_c.real() * b_perp_ + f.p2_c.imag() * b_cross_);
  }
}

BallState LinearFlight::state_at(double t) const {
  BallState s;
  kinematics_at(t, &s.position, &s.velocity);
  s.spin = initial_.spin;
  return s;
}

Vec3 LinearFlight::position_at(double t) const {
  Vec3 p;
  kinematics_at(t, &p, nullptr);
  return p;
}

Vec3 LinearFlight::acceleration(const Vec3& velocity) const {
  return -params_.kv * velocity + params_.km * initial_.spin.cross(velocity) +
         Vec3(0.0, 0.0, -params_.g);
}

void LinearFlight::axis_kinematics(int axis, double t, double* position, double* velocity) const {
  // kinematics_at for one coordinate (the root finders' inner loop).
  if (series_covers(t)) {
    *position = polynomial<kSeriesDegree + 1>(series_position_[axis], t);
    *velocity = polynomial<kSeriesDegree>(series_velocity_[axis], t);
    return;
  }
  closed_form_axis(axis, t, position, velocity);
}

void LinearFlight::closed_form_axis(int axis, double t, double* position, double* velocity) const {
  const PhiValues f = phi_values(params_.kv, omega_, t);
  const int i = axis;
  *velocity = f.e_r * v_par_[i] + f.e_c.real() * v_perp_[i] + f.e_c.imag() * v_cross_[i] +
              t * (f.p1_r * b_par_[i] + f.p1_c.real() * b_perp_[i] + f.p1_c.imag() * b_cross_[i]);
  *position = initial_.position[i] +
              t * (f.p1_r * v_par_[i] + f.p1_c.real() * v_perp_[i] + f.p1_c.imag() * v_cross_[i]) +
              t * t * (f.p2_r * b_par_[i] + f.p2_c.real() * b_perp_[i] + f.p2_c.imag() * b_cross_[i]);
}

void LinearFlight::signed_distance(int axis, double level, double sign, double t, double* f,
                                   double* df) const {
  double p, v;
  axis_kinematics(axis, t, &p, &v);
  *f = sign * (p - level);
  *df = sign * v;
}

double LinearFlight::speed_bound(double t0, double t1) const {
  // d|v|/dt = −Kv|v| + v̂·b ≤ g − Kv|v| (Magnus is ⟂ v). By comparison with that ODE,
  // |v(t)| ≤ S(t) = g/Kv + (|v0| − g/Kv)·e^{−Kv t}, monotone in t (|v0| + g·t when Kv = 0).
  const double g = std::abs(params_.g);
  if (params_.kv <= 0.0) return speed0_ + g * t1;
  const double terminal = g / params_.kv;
  const double t = speed0_ > terminal ? t0 : t1;
  return terminal + (speed0_ - terminal) * std::exp(-params_.kv * t);
}

namespace {
// Adds the evaluations counted in a scope to *out (when not null) as it is left, by any return.
struct EvaluationCount {
  int* out;
  int n = 0;
  ~EvaluationCount() {
    if (out != nullptr) *out += n;
  }
};

// The first h > 0 with c0 + c1·h + ½c2·h² = 0 given c0 ≥ 0, or +∞. Roots from the stable form
// q = −(c1 + sign(c1)·√disc)/2: h = 2q/c2 and h = c0/q (a root at 0 when c0 = 0 is skipped).
double first_positive_root(double c0, double c1, double c2) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (c2 == 0.0) return c1 < 0.0 ? -c0 / c1 : kInf;
  const double disc = c1 * c1 - 2.0 * c2 * c0;
  if (disc < 0.0) return kInf;
  const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
  double best = kInf;
  if (q != 0.0) {
    const double r1 = 2.0 * q / c2, r2 = c0 / q;
    if (r1 > 0.0) best = std::min(best, r1);
    if (r2 > 0.0) best = std::min(best, r2);
  }
  return best;
}
}  // namespace

std::optional<double> LinearFlight::first_root(int axis, double level, double sign, double t_begin,
                                               double t_end, double f_begin, double df_begin,
                                               int* evaluations) const {
  // The first t in [t_begin, t_end] where f(t) = sign·(x_axis(t) − level) ≤ 0, given f > 0
  // just after t_begin (or f = 0 with f' > 0).
  //
  // On [a, a + H], f'' = sign·(b_axis + (Mv)_axis) lies in [−A_lo, A_hi] with
  // A_lo = ‖M‖S − sign·b_axis and A_hi = ‖M‖S + sign·b_axis, S bounding |v|. Then
  //   L(h) = f + f'h − ½A_lo h² ≤ f(a + h) ≤ U(h) = f + f'h + ½A_hi h².
  // No crossing before the first root h_lo of L; a crossing by the first root h_up of U. It is
  // the only one in [a + h_lo, a + h_up] when f' < 0 there (f'(a+h) ≤ f'(a) + A_hi·h), e.g. when
  // A_hi < 0 (gravity beats drag and Magnus: f is concave). Otherwise step to a + h_lo.
  constexpr double kHorizon = 0.25;   // [s] look-ahead over which S holds
  constexpr double kTimeTol = 1e-10;  // [s]
  constexpr int kMaxSteps = 100000;
  const double b_axis = axis == 2 ? -params_.g : 0.0;
  EvaluationCount count{evaluations};
  auto distance = [&](double t, double* f, double* df) {
    ++count.n;
    signed_distance(axis, level, sign, t, f, df);
  };
  double a = t_begin;
  double fa = f_begin, dfa = df_begin;
  for (int step = 0; step < kMaxSteps && a <= t_end; ++step) {
    if (fa < 0.0 || (fa == 0.0 && dfa <= 0.0)) return a;
    const double ms = norm_m_ * speed_bound(a, a + kHorizon);
    const double a_lo = ms - sign * b_axis;
    const double a_hi = ms + sign * b_axis;
    const double h_lo = first_positive_root(fa, dfa, -a_lo);
    const double h_up = first_positive_root(fa, dfa, a_hi);
    const bool unique = a_hi < 0.0 || dfa + a_hi * h_up <= 0.0;
    if (h_up <= kHorizon && unique) {
      double lo = a + std::min(h_lo, h_up), hi = a + h_up;
      if (lo > t_end) return std::nullopt;
      if (hi > t_end) {
        double f_end, df_end;
        distance(t_end, &f_end, &df_end);
        if (f_end > 0.0) return std::nullopt;
        hi = t_end;
      }
      // Safeguarded Newton inside the bracket (f(lo) ≥ 0 ≥ f(hi), one root). It returns a time
      // at or just past the crossing (f ≤ 0), so that a search restarted there does not find
      // the same crossing again. On a concave f (A_hi < 0) Newton from hi stays right of the
      // root, so its last evaluated iterate already qualifies and no extra evaluation is made.
      double t = a_hi < 0.0 ? hi : lo;
      for (int it = 0; it < 100 && hi - lo > kTimeTol; ++it) {
        double ft, dft;
        distance(t, &ft, &dft);
        if (ft > 0.0) {
          lo = t;
        } else {
          hi = t;
          if (ft == 0.0) return t;
        }
        double next = dft < 0.0 ? t - ft / dft : 0.5 * (lo + hi);
        // The bracket's safeguard only for a step that is not converged already: a converged
        // iterate at or just past the root is the bracket's new end, and its step of ~1e-17 s
        // does not land strictly inside the bracket, which sent it to the bracket's midpoint and
        // on through some 25 bisections (15 % of a match's landing solves).
        if (!(std::abs(next - t) < kTimeTol) && !(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - t) < kTimeTol) {
          if (ft <= 0.0) return t;
          break;
        }
        t = next;
      }
      // Converged from the left (or the bracket closed): step just past the root.
      const double past = std::min(hi, std::max(t, lo) + 2.0 * kTimeTol);
      double fp, dfp;
      distance(past, &fp, &dfp);
      return fp <= 0.0 ? past : hi;
    }
    if (a >= t_end) break;
    const double h = std::max(std::min(h_lo, kHorizon), 1e-12);
    a = std::min(a + h, t_end);
    distance(a, &fa, &dfa);
    if (a == t_end && fa > 0.0) return std::nullopt;
  }
  return std::nullopt;
}

std::optional<double> LinearFlight::first_crossing(const Plane& plane, double t_begin, double t_end,
                                                   int* evaluations) const {
  if (evaluations != nullptr) *evaluations = 0;
  if (!(t_end >= t_begin)) return std::nullopt;
  EvaluationCount count{evaluations};
  const int axis = plane.axis;
  double sign;
  if (plane.direction == Plane::kEither) {
    double p, v;
    axis_kinematics(axis, t_begin, &p, &v);
    ++count.n;
    const double d = p - plane.level;
    sign = d > 0.0 ? 1.0 : d < 0.0 ? -1.0 : (v >= 0.0 ? 1.0 : -1.0);
  } else {
    sign = plane.direction == Plane::kFalling ? 1.0 : -1.0;
  }
  double f0, df0;
  signed_distance(axis, plane.level, sign, t_begin, &f0, &df0);
  ++count.n;
  double start = t_begin;
  if (f0 < 0.0 || (f0 == 0.0 && df0 < 0.0)) {
    if (plane.direction == Plane::kEither) return t_begin;
    // On the far side of a directed plane: first come back to it, then cross it.
    // −sign's f and f' are this sign's negated (exactly).
    const auto back = first_root(axis, plane.level, -sign, t_begin, t_end, -f0, -df0, evaluations);
    if (!back) return std::nullopt;
    start = *back;
    signed_distance(axis, plane.level, sign, start, &f0, &df0);
    ++count.n;
    if (f0 <= 0.0 && df0 <= 0.0) {
      // Grazed the plane without coming back: nudge past the touching point.
      start = std::nextafter(start, std::numeric_limits<double>::infinity());
      signed_distance(axis, plane.level, sign, start, &f0, &df0);
      ++count.n;
    }
  }
  return first_root(axis, plane.level, sign, start, t_end, f0, df0, evaluations);
}

std::optional<Crossing> LinearFlight::first_event(std::span<const Plane> planes,
                                                  double t_end) const {
  std::optional<Crossing> best;
  double horizon = t_end;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const auto t = first_crossing(planes[i], 0.0, horizon);
    if (t && (!best || *t < best->time)) {
      best = Crossing{static_cast<int>(i), *t, state_at(*t)};
      horizon = *t;
    }
  }
  return best;
}

}  // namespace pingpong::physics
