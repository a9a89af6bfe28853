#include "engine/physics/world_flight.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include <boost/math/tools/toms748_solve.hpp>
#include <boost/numeric/odeint/stepper/controlled_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>

namespace pingpong::physics {
namespace {

namespace odeint = boost::numeric::odeint;

// (position, velocity): the spin is constant in flight (MODEL §3).
using State = std::array<double, 6>;
using Dopri = odeint::runge_kutta_dopri5<State>;
using Controlled = odeint::controlled_runge_kutta<Dopri>;

State to_state(const BallState& b) {
  return {b.position.x(), b.position.y(), b.position.z(),
          b.velocity.x(), b.velocity.y(), b.velocity.z()};
}

BallState to_ball(const State& x, const Vec3& spin) {
  BallState b;
  b.position = Vec3(x[0], x[1], x[2]);
  b.velocity = Vec3(x[3], x[4], x[5]);
  b.spin = spin;
  return b;
}

bool finite(const State& x) {
  return std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
}

// A step that keeps failing its error test (it cannot, for finite states: the step shrinks
// until it passes) ends the integration rather than looping.
constexpr int kMaxTries = 200;
// How far a flight is integrated at most [s]: far beyond any rally (a ball dropped from 10 m
// lands in 1.5 s), a bound against a caller asking for a state at t = 1e300 (later times read
// the state there).
constexpr double kMaxHorizon = 60.0;
constexpr std::size_t kMaxGaps = 8;
// The longest interval first_fall examines at once [s], over which its graze detection assumes a
// gap's rate changes sign at most once: the Magnus term turns the velocity at km·|ω| ≤ 16 rad/s
// (|ω| ≤ 2,000 rad/s), so a component's sign changes at most every π/16 ≈ 0.2 s, four spans.
constexpr double kGrazeSpan = 0.05;

}  // namespace

struct WorldFlight::Dense {
  std::vector<double> t;     // node times, t[0] = 0
  std::vector<BallState> s;  // node states
  // kAdaptive: the states and derivatives at the nodes, and step k's interpolant (between
  // nodes k and k+1): a copy of the Dormand–Prince stepper just after it took that step, whose
  // stages give its dense output (runge_kutta_dopri5::calc_state).
  std::vector<State> x, dxdt;
  std::vector<Dopri> interp;
  Controlled controlled;
  double dt = 1e-3;     // the next step's trial size
  bool ended = false;   // a non-finite state: no further steps
};

WorldFlight::WorldFlight(const WorldFlightParams& params, const BallState& initial)
    : params_(params), initial_(initial) {}
namespace {

// Finished flights' integration storage, kept per thread for the next flight to reuse: a match
// makes and drops tens of thousands of short flights (the planner's and the robot's predictions),
// and their vectors' allocations and first touches were a few per cent of a camera match's
// instructions. Memory only: a reused Dense is emptied and set up as a new one is, so no result
// depends on it. At most 8 are kept, each of at most 256 nodes (a rally's flights take 10–40),
// so a long flight's storage is not held for the thread's life.
constexpr std::size_t kDensePoolSize = 8;
constexpr std::size_t kDensePoolNodes = 256;

// Templates on the Dense type only because WorldFlight::Dense is private: its members (the
// destructor, dense()) instantiate them with it.
template <typename DenseT>
struct DensePool;
// The thread's pool while it lives (made at the thread's first integration), and whether it is
// gone (the thread is exiting). Both trivially destructible, so a flight destroyed at any time,
// or on a thread that never integrated one, reads them safely and then frees its storage itself.
template <typename DenseT>
thread_local DensePool<DenseT>* dense_pool_here = nullptr;
thread_local bool dense_pool_gone = false;

template <typename DenseT>
struct DensePool {
  std::vector<std::unique_ptr<DenseT>> free;
  DensePool() {
    free.reserve(kDensePoolSize);  // a destructor's push_back never allocates
    dense_pool_here<DenseT> = this;
  }
  ~DensePool() {
    dense_pool_here<DenseT> = nullptr;
    dense_pool_gone = true;
  }
  DensePool(const DensePool&) = delete;
  DensePool& operator=(const DensePool&) = delete;
};

// The thread's pool, made on first use; null once it is gone.
template <typename DenseT>
DensePool<DenseT>* dense_pool() {
  if (dense_pool_gone) return nullptr;
  thread_local DensePool<DenseT> pool;
  return &pool;
}

}  // namespace

WorldFlight::~WorldFlight() {
  if (!dense_) return;
  DensePool<Dense>* pool = dense_pool_here<Dense>;
  if (pool != nullptr && pool->free.size() < kDensePoolSize &&
      dense_->t.capacity() <= kDensePoolNodes) {
    pool->free.push_back(std::move(dense_));
  }
}
WorldFlight::WorldFlight(const WorldFlight& other)
    : params_(other.params_),
      initial_(other.initial_),
      dense_(other.dense_ ? std::make_unique<Dense>(*other.dense_) : nullptr) {}
WorldFlight& WorldFlight::operator=(const WorldFlight& other) {
  if (this != &other) {
    params_ = other.params_;
    initial_ = other.initial_;
    dense_ = other.dense_ ? std::make_unique<Dense>(*other.dense_) : nullptr;
  }
  return *this;
}
WorldFlight::WorldFlight(WorldFlight&&) noexcept = default;
WorldFlight& WorldFlight::operator=(WorldFlight&&) noexcept = default;

Vec3 WorldFlight::acceleration(const Vec3& v) const {
  return -params_.kd * v.norm() * v + params_.km * initial_.spin.cross(v) +
         Vec3(0.0, 0.0, -params_.g);
}

BallState WorldFlight::step(const BallState& s, double dt) const {
  const Vec3& p = s.position;
  const Vec3& v = s.velocity;
  const Vec3 k1v = acceleration(v);
  const Vec3 k1p = v;
  const Vec3 k2v = acceleration(v + 0.5 * dt * k1v);
  const Vec3 k2p = v + 0.5 * dt * k1v;
  const Vec3 k3v = acceleration(v + 0.5 * dt * k2v);
  const Vec3 k3p = v + 0.5 * dt * k2v;
  const Vec3 k4v = acceleration(v + dt * k3v);
  const Vec3 k4p = v + dt * k3v;
  BallState out;
  out.position = p + (dt / 6.0) * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
  out.velocity = v + (dt / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  out.spin = s.spin;
  return out;
}

namespace {

// The flight's right-hand side for Odeint: d(p, v)/dt = (v, a(v)).
struct Rhs {
  const WorldFlight* flight;
  void operator()(const State& x, State& dxdt, double /*t*/) const {
    const Vec3 a = flight->acceleration(Vec3(x[3], x[4], x[5]));
    dxdt = {x[3], x[4], x[5], a.x(), a.y(), a.z()};
  }
};

}  // namespace

WorldFlight::Dense& WorldFlight::dense() const {
  if (!dense_) {
    std::unique_ptr<Dense> d;
    DensePool<Dense>* pool = dense_pool<Dense>();
    if (pool != nullptr && !pool->free.empty()) {
      d = std::move(pool->free.back());
      pool->free.pop_back();
      d->t.clear();
      d->s.clear();
      d->x.clear();
      d->dxdt.clear();
      d->interp.clear();
    } else {
      d = std::make_unique<Dense>();
    }
    // Room for a typical flight's nodes at once (a rally's flights take 10–40 steps): the
    // vectors' growth by doubling was a tenth of a flight's cost in allocations and copies.
    constexpr std::size_t kTypicalNodes = 48;
    d->t.reserve(kTypicalNodes);
    d->s.reserve(kTypicalNodes);
    d->t.push_back(0.0);
    d->s.push_back(initial_);
    if (params_.integrator == WorldFlightParams::Integrator::kAdaptive) {
      const State x0 = to_state(initial_);
      State f0{};
      Rhs{this}(x0, f0, 0.0);
      d->x.reserve(kTypicalNodes);
      d->dxdt.reserve(kTypicalNodes);
      d->interp.reserve(kTypicalNodes);
      d->x.push_back(x0);
      d->dxdt.push_back(f0);
      d->controlled = Controlled(
          Controlled::error_checker_type(params_.tolerance, params_.tolerance),
          Controlled::step_adjuster_type(params_.max_step), Dopri());
      d->dt = std::min(params_.max_step, 1e-3);
    }
    d->ended = !finite(to_state(initial_));
    dense_ = std::move(d);
  }
  return *dense_;
}

std::size_t WorldFlight::steps() const { return dense().t.size() - 1; }

std::vector<double> WorldFlight::node_times() const { return dense().t; }

namespace {

// The helpers take the private Dense by a deduced type: they are the members' own code.

// One more step at the end of the integration; false when it has ended.
template <typename DenseT>
bool add_step_impl(const WorldFlight& flight, DenseT& d) {
  if (d.ended || d.t.back() >= kMaxHorizon) return false;
  const WorldFlightParams& p = flight.params();
  if (p.integrator == WorldFlightParams::Integrator::kRk4) {
    const auto k = static_cast<double>(d.t.size());
    const BallState next = flight.step(d.s.back(), p.step);
    if (!finite(to_state(next))) {
      d.ended = true;
      return false;
    }
    d.t.push_back(k * p.step);
    d.s.push_back(next);
    return true;
  }
  const State in = d.x.back();
  const State din = d.dxdt.back();
  State out{}, dout{};
  double t = d.t.back();
  double dt = std::min(d.dt, p.max_step);
  for (int tries = 0;; ++tries) {
    if (tries >= kMaxTries) {
      d.ended = true;
      return false;
    }
    if (d.controlled.try_step(Rhs{&flight}, in, din, t, out, dout, dt) == odeint::success) break;
  }
  if (!finite(out) || !(t > d.t.back())) {
    d.ended = true;
    return false;
  }
  d.interp.push_back(d.controlled.stepper());
  d.dt = dt;
  d.t.push_back(t);
  d.x.push_back(out);
  d.dxdt.push_back(dout);
  d.s.push_back(to_ball(out, flight.initial().spin));
  return true;
}

}  // namespace

namespace {

// Node k's step holds `t` (t[k] ≤ t < t[k+1]), integrating as far as needed; the last node when
// the integration ended before `t`.
template <typename DenseT>
std::size_t node_before(const WorldFlight& flight, DenseT& d, double t) {
  while (d.t.back() < t && add_step_impl(flight, d)) {
  }
  const auto it = std::upper_bound(d.t.begin(), d.t.end(), t);
  return static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - d.t.begin() - 1, 0));
}

// The state at `t` inside node k's step (t[k] ≤ t ≤ t[k+1]).
template <typename DenseT>
BallState inside(const WorldFlight& flight, const DenseT& d, std::size_t k, double t) {
  if (t == d.t[k] || k + 1 >= d.t.size()) return d.s[k];
  if (t == d.t[k + 1]) return d.s[k + 1];
  if (flight.params().integrator == WorldFlightParams::Integrator::kRk4) {
    return flight.step(d.s[k], t - d.t[k]);
  }
  State x{};
  d.interp[k].calc_state(t, x, d.x[k], d.dxdt[k], d.t[k], d.x[k + 1], d.dxdt[k + 1], d.t[k + 1]);
  return to_ball(x, flight.initial().spin);
}

}  // namespace

BallState WorldFlight::state_at(double t) const {
  if (!(t > 0.0)) return initial_;
  Dense& d = dense();
  const std::size_t k = node_before(*this, d, t);
  return inside(*this, d, k, std::min(t, d.t.back()));
}

Gap plane_gap(const Plane& plane, const BallState& s) {
  double sign = 1.0;  // the gap is sign·(x − level): positive before a crossing
  switch (plane.direction) {
    case Plane::kFalling:
      sign = 1.0;
      break;
    case Plane::kRising:
      sign = -1.0;
      break;
    case Plane::kEither:
    default: {
      const double d = s.position[plane.axis] - plane.level;
      if (d != 0.0) {
        sign = d > 0.0 ? 1.0 : -1.0;
      } else {
        sign = s.velocity[plane.axis] >= 0.0 ? 1.0 : -1.0;
      }
    }
  }
  Gap g;
  g.normal = Vec3::Zero();
  g.normal[plane.axis] = sign;
  g.point = Vec3::Zero();
  g.point[plane.axis] = plane.level;
  return g;
}

std::optional<Crossing> WorldFlight::first_fall(std::span<const Gap> gaps, double t_begin,
                                                double t_end) const {
  t_begin = std::max(t_begin, 0.0);
  t_end = std::min(t_end, kMaxHorizon);
  if (gaps.empty() || !(t_end > t_begin)) return std::nullopt;
  const std::size_t n = std::min(gaps.size(), kMaxGaps);
  Dense& d = dense();
  const double tol = params_.event_tolerance;

  std::size_t k = node_before(*this, d, t_begin);
  double a = t_begin;
  BallState sa = inside(*this, d, k, std::min(a, d.t.back()));
  std::array<bool, kMaxGaps> armed{};
  for (std::size_t i = 0; i < n; ++i) {
    const double f0 = gaps[i].value(a, sa);
    const double r0 = gaps[i].rate(sa);
    if (f0 == 0.0 && r0 < 0.0) return Crossing{static_cast<int>(i), a, sa};
    armed[i] = f0 > 0.0 || (f0 == 0.0 && r0 > 0.0);
  }

  // Roots on the dense output of node k's step, bracketed in [lo, hi].
  auto solve = [&](auto&& fn, double lo, double hi, double f_lo, double f_hi) {
    std::uintmax_t iterations = 100;
    const auto r = boost::math::tools::toms748_solve(
        fn, lo, hi, f_lo, f_hi, [tol](double x, double y) { return std::abs(y - x) <= tol; },
        iterations);
    return r;
  };
  // The first time in (lo, hi] with gap i ≤ 0, given gap(lo) > 0 ≥ gap(hi).
  auto locate = [&](std::size_t i, double lo, double hi, double f_lo, double f_hi) {
    const Gap& g = gaps[i];
    auto f = [&](double t) { return g.value(t, inside(*this, d, k, t)); };
    if (f_hi == 0.0) return hi;
    const auto r = solve(f, lo, hi, f_lo, f_hi);
    return f(r.second) <= 0.0 ? r.second : hi;
  };
  // The time of gap i's extremum inside (lo, hi), its rate changing sign there.
  auto extremum = [&](std::size_t i, double lo, double hi, double r_lo, double r_hi) {
    const Gap& g = gaps[i];
    auto r = [&](double t) { return g.rate(inside(*this, d, k, t)); };
    const auto br = solve(r, lo, hi, r_lo, r_hi);
    return 0.5 * (br.first + br.second);
  };

  while (a < t_end) {
    while (k + 1 >= d.t.size() && add_step_impl(*this, d)) {
    }
    if (k + 1 >= d.t.size()) return std::nullopt;  // the integration ended (non-finite states)
    double b = std::min(d.t[k + 1], t_end);
    // At most kGrazeSpan of a step at a time, however long the step (the robot's model takes
    // steps of up to 0.2 s): the graze checks below assume a gap's rate changes sign at most
    // once in the interval. A step of the world's own (≤ 50 ms) is never split.
    if (b - a > kGrazeSpan * (1.0 + 1e-9)) b = a + kGrazeSpan;
    const BallState sb = inside(*this, d, k, b);
    std::optional<std::pair<double, std::size_t>> best;
    for (std::size_t i = 0; i < n; ++i) {
      const Gap& g = gaps[i];
      const double fa = g.value(a, sa), fb = g.value(b, sb);
      const double ra = g.rate(sa), rb = g.rate(sb);
      std::optional<double> when;
      const bool maximum = ra > 0.0 && rb < 0.0;
      const bool minimum = ra < 0.0 && rb > 0.0;
      if (!armed[i] || !(fa > 0.0)) {
        // Not yet in front (or just touching, rising): it may rise above and fall back within
        // the step, past its maximum.
        if (maximum) {
          const double tm = extremum(i, a, b, ra, rb);
          const double fm = g.value(tm, inside(*this, d, k, tm));
          if (fm > 0.0) {
            armed[i] = true;
            if (fb <= 0.0) when = locate(i, tm, b, fm, fb);
          }
        } else if (fb > 0.0) {
          armed[i] = true;
        }
      } else if (fb <= 0.0) {
        when = locate(i, a, b, fa, fb);
      } else if (minimum) {
        // In front at both ends: a graze dips through the plane and back within the step.
        const double tm = extremum(i, a, b, ra, rb);
        const double fm = g.value(tm, inside(*this, d, k, tm));
        if (fm <= 0.0) when = locate(i, a, tm, fa, fm);
      }
      if (when && (!best || *when < best->first)) best = std::make_pair(*when, i);
    }
    if (best) {
      return Crossing{static_cast<int>(best->second), best->first,
                      inside(*this, d, k, best->first)};
    }
    a = b;
    sa = sb;
    if (b == d.t[k + 1]) ++k;
  }
  return std::nullopt;
}

std::optional<Crossing> WorldFlight::first_event(std::span<const Plane> planes,
                                                 double t_end) const {
  std::array<Gap, kMaxGaps> gaps;
  const std::size_t n = std::min(planes.size(), kMaxGaps);
  for (std::size_t i = 0; i < n; ++i) gaps[i] = plane_gap(planes[i], initial_);
  return first_fall(std::span<const Gap>(gaps.data(), n), 0.0, t_end);
}

std::optional<double> WorldFlight::first_crossing(const Plane& plane, double t_begin,
                                                  double t_end) const {
  const std::array<Gap, 1> gap{plane_gap(plane, state_at(t_begin))};
  const auto c = first_fall(gap, t_begin, t_end);
  if (!c) return std::nullopt;
  return c->time;
}

}  // namespace pingpong::physics
