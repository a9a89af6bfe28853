#include "engine/physics/linear_flight.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

namespace pingpong::physics {
namespace {

using Complex = std::complex<double>;

// φ1(x) = (eˣ − 1)/x and φ2(x) = (eˣ − 1 − x)/x², with their Taylor series near 0 where the
// closed forms cancel catastrophically. Valid for real and complex x.
template <typename T>
void phi_functions(T x, T* exp_x, T* phi1, T* phi2) {
  *exp_x = std::exp(x);
  if (std::abs(x) < 0.5) {
    // φ1 = Σ xᵏ/(k+1)!, φ2 = Σ xᵏ/(k+2)!; 18 terms leave < 1e-19 at |x| = 0.5.
    T term1 = T(1.0);        // xᵏ/(k+1)!
    T term2 = T(0.5);        // xᵏ/(k+2)!
    T s1 = term1, s2 = term2;
    for (int k = 1; k < 18; ++k) {
      term1 *= x / double(k + 1);
      term2 *= x / double(k + 2);
      s1 += term1;
      s2 += term2;
    }
    *phi1 = s1;
    *phi2 = s2;
  } else {
    *phi1 = (*exp_x - T(1.0)) / x;
    *phi2 = (*exp_x - T(1.0) - x) / (x * x);
  }
}

}  // namespace

LinearFlight::LinearFlight(const LinearFlightParams& params, const BallState& initial)
    : params_(params), initial_(initial) {
  const double spin = initial.spin.norm();
  if (spin > 0.0) axis_ = initial.spin / spin;
  omega_ = params.km * spin;
  norm_m_ = std::hypot(params.kv, omega_);
  auto split = [this](const Vec3& a, Vec3* par, Vec3* perp, Vec3* cross) {
    *par = axis_ * axis_.dot(a);
    *perp = a - *par;
    *cross = axis_.cross(a);
  };
  split(initial.velocity, &v_par_, &v_perp_, &v_cross_);
  split(Vec3(0.0, 0.0, -params.g), &b_par_, &b_perp_, &b_cross_);
}

void LinearFlight::kinematics_at(double t, Vec3* position, Vec3* velocity) const {
  // Along ω̂: the real eigenvalue σ = −Kv. In the plane ⟂ ω̂: λ = −Kv + i·omega.
  double e_r, p1_r, p2_r;
  phi_functions(-params_.kv * t, &e_r, &p1_r, &p2_r);
  Complex e_c, p1_c, p2_c;
  phi_functions(Complex(-params_.kv * t, omega_ * t), &e_c, &p1_c, &p2_c);
  const double t2 = t * t;
  // e^{Mt}, M⁻¹(e^{Mt} − I) = t·φ1(Mt), M⁻²(e^{Mt} − I − Mt) = t²·φ2(Mt).
  if (velocity != nullptr) {
    *velocity = e_r * v_par_ + e_c.real() * v_perp_ + e_c.imag() * v_cross_ +
                t * (p1_r * b_par_ + p1_c.real() * b_perp_ + p1_c.imag() * b_cross_);
  }
  if (position != nullptr) {
    *position = initial_.position +
                t * (p1_r * v_par_ + p1_c.real() * v_perp_ + p1_c.imag() * v_cross_) +
                t2 * (p2_r * b_par_ + p2_c.real() * b_perp_ + p2_c.imag() * b_cross_);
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

void LinearFlight::signed_distance(int axis, double level, double sign, double t, double* f,
                                   double* df) const {
  Vec3 p, v;
  kinematics_at(t, &p, &v);
  *f = sign * (p[axis] - level);
  *df = sign * v[axis];
}

double LinearFlight::accel_bound(int axis, double speed, double horizon) const {
  // d|v|/dt = −Kv|v| + v̂·b ≤ g (Magnus is ⟂ v), so |v| ≤ speed + g·horizon on the interval,
  // and |a_axis| ≤ |b_axis| + ‖M‖·|v|.
  const double b_axis = axis == 2 ? params_.g : 0.0;
  return std::abs(b_axis) + norm_m_ * (speed + std::abs(params_.g) * horizon);
}

std::optional<double> LinearFlight::first_root(int axis, double level, double sign, double t_begin,
                                               double t_end) const {
  // Find the first t in [t_begin, t_end] where f(t) = sign·(x_axis(t) − level) ≤ 0, given f > 0
  // just after t_begin (or f = 0 with f' > 0).
  constexpr double kHorizon = 0.25;     // [s] the bound on f'' holds over this look-ahead
  constexpr double kTimeTol = 1e-10;    // [s]
  constexpr int kMaxSteps = 100000;
  double a = t_begin;
  double fa, dfa;
  signed_distance(axis, level, sign, a, &fa, &dfa);
  for (int step = 0; step < kMaxSteps && a <= t_end; ++step) {
    if (fa < 0.0 || (fa == 0.0 && dfa <= 0.0)) return a;
    Vec3 p, v;
    kinematics_at(a, &p, &v);
    const double bound = std::max(accel_bound(axis, v.norm(), kHorizon), 1e-12);
    // Lower bound L(h) = fa + dfa·h − ½Ah² stays > 0 until h_lo: no crossing before a + h_lo.
    const double h_lo = (dfa + std::sqrt(dfa * dfa + 2.0 * bound * fa)) / bound;
    // Upper bound U(h) = fa + dfa·h + ½Ah² reaches 0 at h_up when dfa < 0 and dfa² ≥ 2A·fa;
    // then f is strictly decreasing on [a, a + h_up] (f' ≤ dfa + A·h < 0), so the crossing in
    // [a + h_lo, a + h_up] is unique and bracketed.
    const double disc = dfa * dfa - 2.0 * bound * fa;
    if (dfa < 0.0 && disc >= 0.0) {
      const double h_up = (-dfa - std::sqrt(disc)) / bound;
      if (h_up <= kHorizon) {
        double lo = a + h_lo, hi = a + h_up;
        if (lo > t_end) return std::nullopt;
        if (hi > t_end) {
          double f_end, df_end;
          signed_distance(axis, level, sign, t_end, &f_end, &df_end);
          if (f_end > 0.0) return std::nullopt;
          hi = t_end;
        }
        // Safeguarded Newton inside the bracket (f(lo) ≥ 0 ≥ f(hi), f monotone).
        double t = lo;
        for (int it = 0; it < 100 && hi - lo > kTimeTol; ++it) {
          double ft, dft;
          signed_distance(axis, level, sign, t, &ft, &dft);
          if (ft > 0.0) {
            lo = t;
          } else {
            hi = t;
            if (ft == 0.0) return t;
          }
          double next = dft < 0.0 ? t - ft / dft : 0.5 * (lo + hi);
          if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
          if (std::abs(next - t) < kTimeTol) {
            t = next;
            break;
          }
          t = next;
        }
        return std::clamp(t, lo, hi);
      }
    }
    const double h = std::max(std::min(h_lo, kHorizon), 1e-12);
    if (a >= t_end) break;
    a = std::min(a + h, t_end);
    signed_distance(axis, level, sign, a, &fa, &dfa);
    if (a == t_end && fa > 0.0) return std::nullopt;
  }
  return std::nullopt;
}

std::optional<double> LinearFlight::first_crossing(const Plane& plane, double t_begin,
                                                   double t_end) const {
  if (!(t_end >= t_begin)) return std::nullopt;
  const int axis = plane.axis;
  double sign;
  if (plane.direction == Plane::kEither) {
    Vec3 p, v;
    kinematics_at(t_begin, &p, &v);
    const double d = p[axis] - plane.level;
    sign = d > 0.0 ? 1.0 : d < 0.0 ? -1.0 : (v[axis] >= 0.0 ? 1.0 : -1.0);
  } else {
    sign = plane.direction == Plane::kFalling ? 1.0 : -1.0;
  }
  double f0, df0;
  signed_distance(axis, plane.level, sign, t_begin, &f0, &df0);
  double start = t_begin;
  if (f0 < 0.0 || (f0 == 0.0 && df0 < 0.0)) {
    if (plane.direction == Plane::kEither) return t_begin;
    // On the far side of a directed plane: first come back to it, then cross it.
    const auto back = first_root(axis, plane.level, -sign, t_begin, t_end);
    if (!back) return std::nullopt;
    start = *back;
    double fb, dfb;
    signed_distance(axis, plane.level, sign, start, &fb, &dfb);
    if (fb <= 0.0 && dfb <= 0.0) {
      // Grazed the plane without coming back: nudge past the touching point.
      start = std::nextafter(start, std::numeric_limits<double>::infinity());
    }
  }
  return first_root(axis, plane.level, sign, start, t_end);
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
