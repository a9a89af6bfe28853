// The robot's estimate of the ball from camera frames (MODEL §9): a Kalman filter over the nine
// states (position, velocity, spin) on the world's flight model at nominal coefficients (MODEL §3:
// quadratic drag, Magnus, gravity), through the table bounce with MODEL §4's contact. The
// measurement (the camera's position, H = [I 0 0]) is linear, so the update is the exact one.
//
// The choice, measured on the same seeded flights (tests/engine/perception: solved returns of
// 3–8 m/s at the bounce, |ω| ≤ 150 rad/s, 200 Hz, σ = 2 mm; matched model, 150 flights):
// - unscented prediction (the default): mean NEES 9.57 twenty ms before the bounce (99 % band
//   8.13–9.92), 7.98 twenty-five ms after it; median velocity error 1.2 / 2.3 cm/s;
// - extended prediction (FilterKind::kExtended): NEES 10.62 before (overconfident: linearising
//   drops Magnus' δω × δv term while the spin is still ~100 rad/s unknown; 10.4–10.9 over other
//   seeds), 8.49 after; the same velocity errors;
// - a sliding-window least-squares fit (a quadratic per axis over the frames since the bounce,
//   no model, no spin, no covariance): median velocity error 30 cm/s 40 ms after the bounce,
//   against the filter's 3.8 cm/s.
// The unscented prediction costs 18 sigma points flown per frame instead of a 9×9 variational
// RK4: 10 µs against 6 µs a frame (bench/perception_bench.cpp, RelWithDebInfo, a shared core),
// both far inside the 5 ms frame period.
//
// - Prediction: the state (and, extended, its transition matrix by RK4 on the variational
//   equation with the analytic Jacobian; unscented, 18 sigma points at ±3σ) in RK4 steps of at
//   most `step`.
// - A bounce: when the predicted mean falls through z = 0 over the table, it is carried to the
//   contact (bisection) and the covariance through physics::table_contact by the unscented
//   transform (in both kinds: the contact is far from linear in the spin still in doubt, and its
//   rolling cap is a kink), each sigma point meeting the table at its own time; plus the table's
//   restitution and friction doubt, and a small floor (the rolling cap would make it singular).
// - Process noise: white acceleration noise and a spin random walk stand for the unmodelled
//   coefficient variation (a few % of drag and Magnus: a bias of ~0.2 m/s² that white noise
//   approximates over the filter's memory). In a world varied by 3 % (as in matches) the default
//   filter's mean NEES is 7.4 (not overconfident) and its median velocity error 4.1 cm/s.
// - Spin along the velocity does not act in flight (ω × v = 0): over a drive the covariance keeps
//   the spin along the flight's mean velocity near its prior while the rest is learnt; only the
//   bounce's friction reveals it, partly.
//
// Pure and deterministic: no clock, no draws; the same frames give the same estimate bit for bit.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "engine/physics/types.hpp"
#include "engine/world/camera.hpp"

namespace pingpong::perception {

using physics::BallState;
using physics::Vec3;
using world::Frame;
using Vec9 = Eigen::Matrix<double, 9, 1>;  // (position [m], velocity [m/s], spin [rad/s])
using Mat9 = Eigen::Matrix<double, 9, 9>;

// How the prediction carries the covariance between frames (the bounce is unscented in both).
enum class FilterKind {
  kExtended,   // the transition matrix of the linearised dynamics (RK4 on the variational eq.)
  kUnscented,  // 18 sigma points, each flown in the nominal model
};

struct FilterParams {
  FilterKind kind = FilterKind::kUnscented;  // see the header's comment for the measurement
  physics::WorldFlightParams flight;         // the flight model, nominal coefficients
  physics::ContactParams table_contact = physics::kTableContact;  // the bounce, nominal
  physics::TableParams table;      // a ball meeting z = 0 off this footprint flies on, below it
  double sigma = 0.002;            // the camera's position error, per axis [m]
  int ready_frames = 5;            // frames before ready() (the first 3 initialise) [-]
  double initial_spin_sd = 100.0;  // prior on each spin component, mean 0 [rad/s]
  // Continuous white acceleration noise, per axis [m²/s³]: ≈ b²·τ for the bias b ≈ 0.2 m/s² that
  // a 3 % drag and Magnus error makes at 5 m/s and 80 rad/s, over the filter's memory τ ≈ 0.05 s.
  double acceleration_psd = 0.002;
  // Spin random walk, per component [(rad/s)²/s]: spin is constant in flight; a small walk keeps
  // the filter from locking onto a spin it has seen for long.
  double spin_psd = 0.1;
  double restitution_sd = 0.027;  // the table's e uncertainty at a bounce (3 % of 0.9) [-]
  double friction_sd = 0.0075;    // the table's μ uncertainty at a bounce (3 % of 0.25) [-]
  // A floor added at the bounce: when the rolling cap binds, the contact pins the outgoing spin
  // to the outgoing velocity exactly and the covariance would be singular there.
  double bounce_velocity_sd = 0.0005;  // per component [m/s]
  double bounce_spin_sd = 0.02;        // per component [rad/s]
  double step = 1e-3;                  // largest integration step [s]
  // The largest step of the forecasts past the frames (estimate_after_bounce,
  // mean_after_next_bounce: a few hundred milliseconds ahead, asked every frame); 0: `step`.
  double forecast_step = 0.0;
};

struct Estimate {
  bool valid = false;  // false before ready()
  double time = 0.0;   // [s], the flight's time (0 = the ball left the opponent's racket)
  BallState state;
  Mat9 covariance = Mat9::Zero();     // of (position, velocity, spin), SI units squared
  int frames = 0;                     // frames behind it
  std::optional<double> bounce_time;  // the table bounce it has passed (estimated) [s]
};

// The state vector of a ball and back.
Vec9 to_vector(const BallState& s);
BallState to_state(const Vec9& x);

class BallFilter {
 public:
  explicit BallFilter(const FilterParams& params = {});

  // Frames in the order taken (a frame older than the filter's time is ignored). The robot
  // passes only frames whose time_available has come; the filter uses time_taken.
  void add_frame(const Frame& frame);
  bool ready() const { return initialised_ && frames_ >= params_.ready_frames; }
  int frames() const { return frames_; }
  double time() const { return time_; }  // of the latest frame used [s]

  // The estimate predicted to `t` [s] (forward through a bounce if one comes first). Earlier than
  // time(): retrodicted in flight, but never back past the last bounce the filter went through —
  // there the estimate just after that bounce (which the planner wants as its t = 0).
  Estimate estimate_at(double t) const;
  // The estimate just after the table bounce, the planner's t = 0: the bounce the filter passed
  // (retrodicted to it) or else the next one it predicts within `horizon` seconds of time().
  // nullopt before ready() or when no bounce on the table comes within the horizon.
  std::optional<Estimate> estimate_after_bounce(double horizon = 1.0) const;
  // The estimate now: at time().
  Estimate estimate() const { return estimate_at(time_); }

  // The mean alone, flown forward from time() in the nominal model through at most one table
  // bounce (no covariance: a few RK4 steps, for checking a plan at every frame). `t` ≥ time();
  // for an earlier t, the mean at time(). `bounce_time`, when given, receives the bounce the
  // flight passed (or the filter's own, else nullopt).
  BallState mean_at(double t, std::optional<double>* bounce_time = nullptr) const;
  // The mean just after the next table bounce within `horizon` seconds of time() (whatever
  // bounces the filter passed before): its time and state. nullopt before ready() or when none
  // comes in time.
  std::optional<std::pair<double, BallState>> mean_after_next_bounce(double horizon = 1.0) const;

  // The last table bounce the filter passed [s], if any.
  std::optional<double> bounce_time() const { return bounce_time_; }

  const FilterParams& params() const { return params_; }

 private:
  FilterParams params_;
  std::vector<Frame> first_;  // frames kept until the filter initialises
  bool initialised_ = false;
  int frames_ = 0;
  double time_ = 0.0;
  Vec9 x_ = Vec9::Zero();
  Mat9 p_ = Mat9::Zero();
  std::optional<double> bounce_time_;

  // The mean's first table bounce within `horizon` of time() and the mean meeting the table
  // then, kept until the next frame: the robot asks for it twice a frame (mean_after_next_bounce,
  // and estimate_after_bounce's unscented prediction starts with the same search). Not for
  // concurrent use of one filter, which a robot turn never makes.
  struct NextBounce {
    int frames = -1;  // the frames_ and horizon it was found for (-1: none yet)
    double horizon = 0.0;
    std::optional<double> time;
    Vec9 at_contact = Vec9::Zero();
  };
  const NextBounce& next_bounce(double horizon) const;
  mutable NextBounce next_bounce_;
};

// The mean and covariance carried from `t_from` to `t_to` ≥ t_from in the nominal model, through
// at most one table bounce per step; the bounce time is written to `bounce_time` when one occurs.
// Exposed for tests and for callers that predict without a filter.
// With `stop_at_bounce`, it stops just after the first bounce (x, p are then at *bounce_time).
void predict(const FilterParams& params, Vec9& x, Mat9& p, double t_from, double t_to,
             std::optional<double>* bounce_time, bool stop_at_bounce = false);

}  // namespace pingpong::perception
