#include "engine/perception/ball_filter.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "engine/perception/sigma_points.hpp"
#include "engine/physics/contact.hpp"

namespace pingpong::perception {
namespace {

using Mat3 = Eigen::Matrix3d;

Mat3 cross_matrix(const Vec3& a) {
  Mat3 m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

// The world's acceleration v̇ = −kd|v|v + km ω × v − g ẑ, one expression for every step below
// (so that the mean's step and the full one agree bit for bit).
// Inlined: every RK4 step below calls it four times, and as a call it was a fifth of a camera
// match's time.
[[gnu::always_inline]] inline Vec3 acceleration(const physics::WorldFlightParams& f, const Vec3& v,
                                                const Vec3& w) {
  return -f.kd * v.norm() * v + f.km * w.cross(v) + Vec3(0.0, 0.0, -f.g);
}

// dx/dt of the world's model: ṗ = v, v̇ = acceleration, ω̇ = 0.
Vec9 dynamics(const physics::WorldFlightParams& f, const Vec9& x) {
  const Vec3 v = x.segment<3>(3);
  const Vec3 w = x.segment<3>(6);
  Vec9 d = Vec9::Zero();
  d.segment<3>(0) = v;
  d.segment<3>(3) = acceleration(f, v, w);
  return d;
}

// ∂(dx/dt)/∂x. ∂(|v|v)/∂v = |v|I + v vᵀ/|v| (→ 0 as v → 0); ∂(ω × v)/∂ω = −[v]×.
Mat9 jacobian(const physics::WorldFlightParams& f, const Vec9& x) {
  const Vec3 v = x.segment<3>(3);
  const Vec3 w = x.segment<3>(6);
  const double speed = v.norm();
  Mat9 a = Mat9::Zero();
  a.block<3, 3>(0, 3) = Mat3::Identity();
  Mat3 drag = speed * Mat3::Identity();
  if (speed > 1e-12) drag += v * v.transpose() / speed;
  a.block<3, 3>(3, 3) = -f.kd * drag + f.km * cross_matrix(w);
  a.block<3, 3>(3, 6) = -f.km * cross_matrix(v);
  return a;
}

// One RK4 step of the mean alone (rk4 without Φ): the same arithmetic on its position and
// velocity, in the same order, as the full step below, and its spin left as it is (ω̇ = 0 makes
// the full step add zero to it), so the same result at a third less work.
void rk4_mean(const physics::WorldFlightParams& f, Vec9& x, double h) {
  const Vec3 w = x.segment<3>(6);
  auto accel = [&](const Vec3& v) { return acceleration(f, v, w); };
  const Vec3 v = x.segment<3>(3);
  const Vec3 a1 = accel(v);
  const Vec3 v2 = v + 0.5 * h * a1;
  const Vec3 a2 = accel(v2);
  const Vec3 v3 = v + 0.5 * h * a2;
  const Vec3 a3 = accel(v3);
  const Vec3 v4 = v + h * a3;
  const Vec3 a4 = accel(v4);
  x.segment<3>(0) += (h / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4);
  x.segment<3>(3) += (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

// One RK4 step of the state and of its transition matrix Φ (Φ̇ = A(x)Φ, Φ(0) = I).
void rk4(const physics::WorldFlightParams& f, Vec9& x, Mat9* phi, double h) {
  if (phi == nullptr) {
    rk4_mean(f, x, h);
    return;
  }
  const Vec9 k1 = dynamics(f, x);
  const Vec9 x2 = x + 0.5 * h * k1;
  const Vec9 k2 = dynamics(f, x2);
  const Vec9 x3 = x + 0.5 * h * k2;
  const Vec9 k3 = dynamics(f, x3);
  const Vec9 x4 = x + h * k3;
  const Vec9 k4 = dynamics(f, x4);
  if (phi != nullptr) {
    // Lazy (coefficient-based) products: at 9 × 9 × 9 Eigen's blocked product packs its operands
    // first, which costs more than the multiplications.
    const Mat9 K1 = jacobian(f, x);
    const Mat9 K2 = jacobian(f, x2).lazyProduct(Mat9::Identity() + 0.5 * h * K1);
    const Mat9 K3 = jacobian(f, x3).lazyProduct(Mat9::Identity() + 0.5 * h * K2);
    const Mat9 K4 = jacobian(f, x4).lazyProduct(Mat9::Identity() + h * K3);
    *phi = Mat9::Identity() + (h / 6.0) * (K1 + 2.0 * K2 + 2.0 * K3 + K4);
  }
  x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// Φ P Φᵀ: a covariance carried through a linearised step, in lazy products (see rk4).
Mat9 transported(const Mat9& phi, const Mat9& p) {
  const Mat9 phi_p = phi.lazyProduct(p);
  return phi_p.lazyProduct(phi.transpose());
}

// Process noise over |h| seconds: white acceleration (the discrete form of a continuous PSD on
// each axis' position–velocity pair) and a spin random walk.
Mat9 process_noise(const FilterParams& params, double h) {
  const double dt = std::abs(h);
  const double q = params.acceleration_psd;
  Mat9 n = Mat9::Zero();
  for (int i = 0; i < 3; ++i) {
    n(i, i) = q * dt * dt * dt / 3.0;
    n(i, i + 3) = n(i + 3, i) = q * dt * dt / 2.0;
    n(i + 3, i + 3) = q * dt;
    n(i + 6, i + 6) = params.spin_psd * dt;
  }
  return n;
}

// A root of `p`: L with L Lᵀ = p (Cholesky; for a semi-definite p, from its eigen-decomposition).
Mat9 root_of(const Mat9& p) {
  Eigen::LLT<Mat9> llt(p);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  Eigen::SelfAdjointEigenSolver<Mat9> eig(p);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

Vec9 bounce_of(const Vec9& x, const physics::ContactParams& table) {
  const auto after = physics::table_contact(to_state(x), table);
  return after ? to_vector(*after) : x;
}

// The state at the contact's moment t_b carried through the contact, for a state `x` near the
// table at t_b: it flies (to first order) the τ = −z/ż to z = 0, bounces, and flies −τ back, so
// a state that would have met the table earlier or later is compared at the same time t_b.
Vec9 through_contact(const FilterParams& params, const Vec9& x) {
  if (!(x[5] < 0.0)) return x;  // not approaching: no contact
  const double tau = -x[2] / x[5];
  Vec9 at = x + tau * dynamics(params.flight, x);
  at[2] = 0.0;
  const Vec9 out = bounce_of(at, params.table_contact);
  return out - tau * dynamics(params.flight, out);
}

// The 18 sigma points of (x, p) at ±3σ (√(n + κ) with n = 9, κ = 0): x ± 3·column j of a root.
std::array<Vec9, 18> sigma_points(const Vec9& x, const Mat9& p) {
  const Mat9 root = root_of(p);
  std::array<Vec9, 18> points;
  for (int j = 0; j < 9; ++j) {
    points[static_cast<std::size_t>(2 * j)] = x + 3.0 * root.col(j);
    points[static_cast<std::size_t>(2 * j + 1)] = x - 3.0 * root.col(j);
  }
  return points;
}

// The mean and covariance of 18 equally weighted points: the covariance (1/18) Σ dⱼ dⱼᵀ with
// dⱼ = pointⱼ − mean, its lower triangle summed and mirrored (exactly symmetric, half the
// multiplications of the 18 outer products).
struct Moments {
  Vec9 mean;
  Mat9 covariance;
};
Moments sample_moments(const std::array<Vec9, 18>& points) {
  Moments m;
  m.mean = Vec9::Zero();
  for (const Vec9& point : points) m.mean += point / 18.0;
  Eigen::Matrix<double, 18, 9> d;  // a point's deviation a row: a coordinate's 18 are contiguous
  for (int j = 0; j < 18; ++j) {
    d.row(j) = (points[static_cast<std::size_t>(j)] - m.mean).transpose();
  }
  for (int c = 0; c < 9; ++c) {
    for (int r = c; r < 9; ++r) {
      m.covariance(r, c) = m.covariance(c, r) = d.col(r).dot(d.col(c)) / 18.0;
    }
  }
  return m;
}

// The mean and covariance through the bounce, by the unscented transform of through_contact:
// the contact is far from linear in the spin the filter still doubts (r·ω of 100 rad/s is 2 m/s
// of slip, as large as the slip itself, and the rolling cap is a kink), and linearising it there
// was measured to make the filter overconfident after the bounce (mean NEES ≫ 9). 18 symmetric
// sigma points at ±3σ (κ = 0), so every weight is positive. Then the table's coefficient doubt,
// J_c diag(σ_e², σ_μ²) J_cᵀ (J_c by central differences), and the contact's floor.
void bounce(const FilterParams& params, Vec9& x, Mat9& p) {
  std::array<Vec9, 18> out = sigma_points(x, p);
  for (Vec9& o : out) o = through_contact(params, o);
  const Moments m = sample_moments(out);
  Mat9 cov = m.covariance;
  Eigen::Matrix<double, 9, 2> jc;
  for (int k = 0; k < 2; ++k) {
    constexpr double h = 1e-5;
    physics::ContactParams up = params.table_contact, down = params.table_contact;
    (k == 0 ? up.restitution : up.friction) += h;
    (k == 0 ? down.restitution : down.friction) -= h;
    jc.col(k) = (bounce_of(x, up) - bounce_of(x, down)) / (2.0 * h);
  }
  const Eigen::Vector2d var(params.restitution_sd * params.restitution_sd,
                            params.friction_sd * params.friction_sd);
  cov += jc * var.asDiagonal() * jc.transpose();
  for (int i = 3; i < 6; ++i) cov(i, i) += params.bounce_velocity_sd * params.bounce_velocity_sd;
  for (int i = 6; i < 9; ++i) cov(i, i) += params.bounce_spin_sd * params.bounce_spin_sd;
  x = m.mean;
  x[2] = 0.0;
  p = cov;
}

void symmetrise(Mat9& p) { p = 0.5 * (p + p.transpose()).eval(); }

}  // namespace

Vec9 to_vector(const BallState& s) {
  Vec9 x;
  x << s.position, s.velocity, s.spin;
  return x;
}

BallState to_state(const Vec9& x) {
  BallState s;
  s.position = x.segment<3>(0);
  s.velocity = x.segment<3>(3);
  s.spin = x.segment<3>(6);
  return s;
}

namespace {

// `dt` seconds of flight (no bounce) for the unscented filter: 18 sigma points at ±3σ, each
// integrated in RK4 steps of at most params.step, then the process noise.
void unscented_flight(const FilterParams& params, Vec9& x, Mat9& p, double dt) {
  if (!(dt > 0.0)) return;
  const auto steps = std::max(1, static_cast<int>(std::ceil(dt / params.step - 1e-9)));
  const double h = dt / static_cast<double>(steps);
  std::array<Vec9, 18> points = sigma_points(x, p);
  fly_sigma_points(params.flight, points, steps, h);  // as rk4() would fly each, as a batch
  const Moments m = sample_moments(points);
  x = m.mean;
  p = m.covariance + process_noise(params, dt);
  symmetrise(p);
}

// The time in [0, h] at which the mean `x`, stepped from z > 0, meets z = 0; 0 when it is at or
// below the table already. The height after one RK4 step of τ is smooth in τ, so regula falsi
// (the Illinois variant: a side kept twice halves the other's height) finds it in 4–6 steps
// where bisection to 1e-9 s took 23: the moment its height is within 1e-12 m of the table, or
// else the end at or below the table of a bracket of 1e-9 s.
double contact_in_step(const FilterParams& params, const Vec9& x, double h) {
  if (!(x[2] > 0.0)) return 0.0;
  auto height_after = [&](double tau) {
    Vec9 m = x;
    rk4(params.flight, m, nullptr, tau);
    return m[2];
  };
  double lo = 0.0, hi = h, z_lo = x[2], z_hi = height_after(h);
  if (!(z_hi <= 0.0)) return hi;  // not below the table by the step's end: nothing to find
  int kept = 0;                   // +1: the last step moved hi; −1: it moved lo
  for (int it = 0; it < 100 && hi - lo > 1e-9; ++it) {
    double tau = (lo * z_hi - hi * z_lo) / (z_hi - z_lo);  // where the chord meets z = 0
    if (!(tau > lo && tau < hi)) tau = 0.5 * (lo + hi);
    const double z = height_after(tau);
    if (z <= 0.0) {
      hi = tau;
      z_hi = z;
      if (kept == 1) z_lo *= 0.5;
      kept = 1;
    } else {
      lo = tau;
      z_lo = z;
      if (kept == -1) z_hi *= 0.5;
      kept = -1;
    }
    if (std::abs(z) <= 1e-12) return tau;  // at the table to a picometre
  }
  return hi;
}

// The mean's first bounce on the table in (t, t_end], if any, by stepping it as the extended
// filter does: its time, and into *at_contact (when given) the mean then, z set to 0 (the
// unscented filter carries its points there itself).
std::optional<double> mean_bounce(const FilterParams& params, Vec9 x, double t, double t_end,
                                  Vec9* at_contact = nullptr) {
  const double span = t_end - t;
  if (!(span > 0.0)) return std::nullopt;
  const auto steps = std::max(1, static_cast<int>(std::ceil(span / params.step - 1e-9)));
  const double h = span / static_cast<double>(steps);
  for (int k = 0; k < steps; ++k) {
    Vec9 next = x;
    rk4(params.flight, next, nullptr, h);
    if (next[2] <= 0.0 && next[5] < 0.0 && (x[2] > 0.0 || x[5] < 0.0)) {
      const double hi = contact_in_step(params, x, h);
      Vec9 at = x;
      rk4(params.flight, at, nullptr, hi);
      if (params.table.on_table(at[0], at[1])) {
        if (at_contact != nullptr) {
          *at_contact = at;
          (*at_contact)[2] = 0.0;
        }
        return t + static_cast<double>(k) * h + hi;
      }
    }
    x = next;
  }
  return std::nullopt;
}

// `first_hit`, when given: mean_bounce(params, x, t_from, t_to) already found (the filter's
// NextBounce), so the first search is not made again.
void predict_unscented(const FilterParams& params, Vec9& x, Mat9& p, double t_from, double t_to,
                       std::optional<double>* bounce_time, bool stop_at_bounce,
                       const std::optional<double>* first_hit = nullptr) {
  double t = t_from;
  while (t < t_to) {
    const std::optional<double> hit =
        first_hit != nullptr ? *first_hit : mean_bounce(params, x, t, t_to);
    first_hit = nullptr;
    const double until = hit ? *hit : t_to;
    unscented_flight(params, x, p, until - t);
    t = until;
    if (!hit) break;
    bounce(params, x, p);  // its sigma points meet the table each at its own time
    if (bounce_time != nullptr) *bounce_time = *hit;
    if (stop_at_bounce || !(x[5] > 0.0)) break;  // (settled: nothing more to fly)
  }
}

}  // namespace

void predict(const FilterParams& params, Vec9& x, Mat9& p, double t_from, double t_to,
             std::optional<double>* bounce_time, bool stop_at_bounce) {
  if (params.kind == FilterKind::kUnscented) {
    predict_unscented(params, x, p, t_from, t_to, bounce_time, stop_at_bounce);
    return;
  }
  const double span = t_to - t_from;
  if (!(span > 0.0)) return;
  const double max_step = params.step > 0.0 ? params.step : 1e-3;
  const auto steps = static_cast<int>(std::ceil(span / max_step - 1e-9));
  const double h = span / static_cast<double>(std::max(steps, 1));
  double t = t_from;
  for (int k = 0; k < std::max(steps, 1); ++k) {
    Vec9 next = x;
    Mat9 phi;
    rk4(params.flight, next, &phi, h);
    // A mean already at or below z = 0 and falling (a measurement update can put it there just
    // before a bounce) bounces at once rather than flying through the table.
    if (next[2] <= 0.0 && next[5] < 0.0 && (x[2] > 0.0 || x[5] < 0.0)) {
      // The ball meets the table within this step: bisect for the contact, bounce, fly on.
      const double hi = contact_in_step(params, x, h);
      Vec9 before = x;
      Mat9 phi_before;
      rk4(params.flight, before, &phi_before, hi);
      if (!params.table.on_table(before[0], before[1])) {
        // Past the table's edge: no bounce, and below z = 0 no later one is looked for.
        p = transported(phi, p) + process_noise(params, h);
        x = next;
        t += h;
        symmetrise(p);
        continue;
      }
      p = transported(phi_before, p) + process_noise(params, hi);
      before[2] = 0.0;
      Vec9 after = before;
      bounce(params, after, p);
      if (bounce_time != nullptr) *bounce_time = t + hi;
      if (stop_at_bounce) {
        x = after;
        symmetrise(p);
        return;
      }
      const double rest = h - hi;
      if (rest > 0.0) {
        Mat9 phi_after;
        rk4(params.flight, after, &phi_after, rest);
        p = transported(phi_after, p) + process_noise(params, rest);
      }
      next = after;
    } else {
      p = transported(phi, p) + process_noise(params, h);
    }
    x = next;
    t += h;
    symmetrise(p);
  }
}

BallFilter::BallFilter(const FilterParams& params) : params_(params) {}

void BallFilter::add_frame(const Frame& frame) {
  const double sigma2 = params_.sigma * params_.sigma;
  if (!initialised_) {
    if (!first_.empty() && !(frame.time_taken > first_.back().time_taken)) return;
    first_.push_back(frame);
    ++frames_;
    if (first_.size() < 3) return;
    // Position and velocity at the third frame by the three-point backward difference (exact
    // for a parabola, so the unknown but nearly constant Magnus and drag accelerations do not
    // bias it); its covariance follows from the weights. Spin: zero, with a wide prior.
    const double t0 = first_[0].time_taken, t1 = first_[1].time_taken, t2 = first_[2].time_taken;
    const double w0 = (t2 - t1) / ((t0 - t1) * (t0 - t2));
    const double w1 = (t2 - t0) / ((t1 - t0) * (t1 - t2));
    const double w2 = 1.0 / (t2 - t0) + 1.0 / (t2 - t1);
    x_.setZero();
    x_.segment<3>(0) = first_[2].position;
    x_.segment<3>(3) = w0 * first_[0].position + w1 * first_[1].position + w2 * first_[2].position;
    p_.setZero();
    for (int i = 0; i < 3; ++i) {
      p_(i, i) = sigma2;
      p_(i, i + 3) = p_(i + 3, i) = sigma2 * w2;
      p_(i + 3, i + 3) = sigma2 * (w0 * w0 + w1 * w1 + w2 * w2);
      p_(i + 6, i + 6) = params_.initial_spin_sd * params_.initial_spin_sd;
    }
    time_ = t2;
    initialised_ = true;
    first_.clear();
    return;
  }
  if (!(frame.time_taken >= time_)) return;
  predict(params_, x_, p_, time_, frame.time_taken, &bounce_time_);
  time_ = frame.time_taken;
  // Update with the measured position (H = [I 0 0], R = σ²I), Joseph form for a covariance
  // that stays symmetric positive definite.
  const Vec3 innovation = frame.position - x_.segment<3>(0);
  const Eigen::Matrix3d s = p_.block<3, 3>(0, 0) + sigma2 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, 9, 3> gain =
      p_.block<9, 3>(0, 0) * s.llt().solve(Eigen::Matrix3d::Identity());
  x_ += gain * innovation;
  // (I − K H) P (I − K H)ᵀ + σ² K Kᵀ, the products taken on H's structure: (I − K H) P is
  // P − K (H P), and Q (I − K H)ᵀ is Q − (Q Hᵀ) Kᵀ. Coefficient-based (lazy) products: at 9 × 3 × 9
  // Eigen would take its blocked matrix product, whose packing costs more than the arithmetic.
  const Mat9 q = p_ - gain.lazyProduct(p_.topRows<3>());
  p_ = q - q.leftCols<3>().lazyProduct(gain.transpose()) +
       (sigma2 * gain).lazyProduct(gain.transpose());
  symmetrise(p_);
  ++frames_;
}

Estimate BallFilter::estimate_at(double t) const {
  Estimate e;
  if (!ready()) return e;
  Vec9 x = x_;
  Mat9 p = p_;
  e.bounce_time = bounce_time_;
  if (t >= time_) {
    predict(params_, x, p, time_, t, &e.bounce_time);
    e.time = t;
  } else {
    // Retrodiction in flight: integrate backwards, never past the last bounce passed. The
    // linearised transition serves both kinds here: once frames have come the covariance is small
    // and the flight over it nearly linear.
    const double to = bounce_time_ ? std::max(t, *bounce_time_) : t;
    const double span = time_ - to;
    const auto steps = static_cast<int>(std::ceil(span / params_.step - 1e-9));
    const double h = -span / static_cast<double>(std::max(steps, 1));
    for (int k = 0; k < std::max(steps, 1) && span > 0.0; ++k) {
      Mat9 phi;
      rk4(params_.flight, x, &phi, h);
      p = transported(phi, p) + process_noise(params_, h);
      symmetrise(p);
    }
    e.time = to;
  }
  e.valid = true;
  e.state = to_state(x);
  e.covariance = p;
  e.frames = frames_;
  return e;
}

namespace {

// The forecasts' parameters: steps of forecast_step when it is set.
FilterParams forecast_params(const FilterParams& params) {
  FilterParams f = params;
  if (params.forecast_step > 0.0) f.step = params.forecast_step;
  return f;
}

// The mean from t_from to t_to in RK4 steps of at most params.step, through the first table
// bounce; the bounce's time into *bounce_time.
void fly_mean(const FilterParams& params, Vec9& x, double t_from, double t_to,
              std::optional<double>* bounce_time) {
  double t = t_from;
  Vec9 at_contact;
  if (const std::optional<double> hit = mean_bounce(params, x, t, t_to, &at_contact)) {
    // The mean where the search found it meeting the table (not flown there a second time).
    x = bounce_of(at_contact, params.table_contact);
    if (bounce_time != nullptr) *bounce_time = *hit;
    t = *hit;
  }
  const double span = t_to - t;
  if (!(span > 0.0)) return;
  const auto steps = std::max(1, static_cast<int>(std::ceil(span / params.step - 1e-9)));
  for (int k = 0; k < steps; ++k) rk4(params.flight, x, nullptr, span / steps);
}

}  // namespace

BallState BallFilter::mean_at(double t, std::optional<double>* bounce_time) const {
  Vec9 x = x_;
  std::optional<double> bounce = bounce_time_;
  if (t > time_) fly_mean(params_, x, time_, t, &bounce);
  if (bounce_time != nullptr) *bounce_time = bounce;
  return to_state(x);
}

const BallFilter::NextBounce& BallFilter::next_bounce(double horizon) const {
  if (next_bounce_.frames != frames_ || next_bounce_.horizon != horizon) {
    next_bounce_.frames = frames_;
    next_bounce_.horizon = horizon;
    next_bounce_.time =
        mean_bounce(forecast_params(params_), x_, time_, time_ + horizon, &next_bounce_.at_contact);
  }
  return next_bounce_;
}

std::optional<std::pair<double, BallState>> BallFilter::mean_after_next_bounce(
    double horizon) const {
  if (!ready()) return std::nullopt;
  // As fly_mean to the bounce would give it: the mean where the search met the table, bounced.
  const NextBounce& next = next_bounce(horizon);
  if (!next.time) return std::nullopt;
  return std::make_pair(*next.time, to_state(bounce_of(next.at_contact, params_.table_contact)));
}

std::optional<Estimate> BallFilter::estimate_after_bounce(double horizon) const {
  if (!ready()) return std::nullopt;
  if (bounce_time_) return estimate_at(*bounce_time_);
  Estimate e;
  Vec9 x = x_;
  Mat9 p = p_;
  const FilterParams forecast = forecast_params(params_);
  if (params_.kind == FilterKind::kUnscented) {
    const NextBounce& next = next_bounce(horizon);
    predict_unscented(forecast, x, p, time_, time_ + horizon, &e.bounce_time, true, &next.time);
  } else {
    predict(forecast, x, p, time_, time_ + horizon, &e.bounce_time, true);
  }
  if (!e.bounce_time) return std::nullopt;
  e.valid = true;
  e.time = *e.bounce_time;
  e.state = to_state(x);
  e.covariance = p;
  e.frames = frames_;
  return e;
}

}  // namespace pingpong::perception
