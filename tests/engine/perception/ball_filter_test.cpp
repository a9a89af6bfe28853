// Tests of the ball filter (engine/perception/ball_filter.hpp, MODEL §9): convergence on
// noiseless frames, accuracy after the bounce on the robot's half, a consistent covariance (NEES),
// the weak observability of spin along the velocity, the bounce, determinism — and the
// measurements behind the choices: unscented over extended prediction, a filter over a
// sliding-window fit.
#include "engine/perception/ball_filter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "tests/engine/perception/flights.hpp"

namespace pingpong::perception {
namespace {

using testing::draw_flight;
using testing::Flight;
using testing::truth_at;

struct Errors {
  double position = 0.0;     // |Δp| [m]
  double velocity = 0.0;     // |Δv| [m/s]
  double spin_across = 0.0;  // |Δω| across the velocity [rad/s]
  double nees = 0.0;         // eᵀ P⁻¹ e over the 9 states
  Estimate estimate;
};

Errors compare(const Estimate& e, const physics::BallState& truth) {
  Errors out;
  out.estimate = e;
  const Vec9 err = to_vector(e.state) - to_vector(truth);
  out.position = err.segment<3>(0).norm();
  out.velocity = err.segment<3>(3).norm();
  const Vec3 along = truth.velocity.normalized();
  const Vec3 dw = err.segment<3>(6);
  out.spin_across = (dw - dw.dot(along) * along).norm();
  out.nees = err.dot(e.covariance.ldlt().solve(err));
  return out;
}

// Feeds the filter the flight's frames taken up to `t_eval` and compares its estimate at t_eval.
Errors track(const Flight& f, const world::CameraParams& camera, const FilterParams& params,
             double t_eval, Rng& rng) {
  const auto frames = world::take_frames(f.trajectory, f.sim, t_eval, camera, rng);
  BallFilter filter(params);
  for (const auto& frame : frames) filter.add_frame(frame);
  return compare(filter.estimate_at(t_eval), truth_at(f, t_eval));
}

// A filter whose model is the truth's: no process noise, exact table coefficients.
FilterParams matched(FilterKind kind = FilterKind::kUnscented) {
  FilterParams p;
  p.kind = kind;
  p.acceleration_psd = 0.0;
  p.spin_psd = 0.0;
  p.restitution_sd = 0.0;
  p.friction_sd = 0.0;
  return p;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(BallFilter, ConvergesOnNoiselessFrames) {
  Rng rng(11);
  const world::CameraParams exact{200.0, 0.0, 0.010};
  FilterParams params = matched();
  params.sigma = 1e-4;  // frames are exact; a small σ keeps the update well conditioned
  int shrinking = 0;
  const int flights = 10;
  for (int i = 0; i < flights; ++i) {
    const Flight f = draw_flight(rng);
    // Before the bounce: after 6, 20 and (just before the bounce) all frames of the flight.
    const double late = std::floor((f.bounce_time - 1e-3) * 200.0) / 200.0;
    const Errors a = track(f, exact, params, 5.0 / 200.0, rng);
    const Errors b = track(f, exact, params, 19.0 / 200.0, rng);
    const Errors c = track(f, exact, params, late, rng);
    EXPECT_LT(c.velocity, a.velocity) << "flight " << i;
    EXPECT_LT(c.velocity, 2e-3) << "flight " << i;
    EXPECT_LT(c.spin_across, b.spin_across + 1e-9) << "flight " << i;
    if (c.velocity < b.velocity && b.velocity < a.velocity && c.spin_across < a.spin_across) {
      ++shrinking;
    }
  }
  EXPECT_GE(shrinking, flights - 1);
}

TEST(BallFilter, AccurateAfterTheBounce) {
  Rng rng(21);
  const world::CameraParams camera;  // 200 Hz, σ = 2 mm
  std::vector<double> pos, vel, spin;
  const int flights = 60;
  for (int i = 0; i < flights; ++i) {
    const Flight f = draw_flight(rng);
    const Errors e = track(f, camera, FilterParams{}, f.bounce_time + 0.04, rng);
    ASSERT_TRUE(e.estimate.valid);
    ASSERT_TRUE(e.estimate.bounce_time.has_value());
    EXPECT_NEAR(*e.estimate.bounce_time, f.bounce_time, 2e-3) << "flight " << i;
    pos.push_back(e.position);
    vel.push_back(e.velocity);
    spin.push_back(e.spin_across);
  }
  std::printf(
      "after the bounce (+40 ms), %d flights: position median %.2f mm p90 %.2f mm max %.2f mm\n"
      "  velocity median %.1f cm/s p90 %.1f cm/s max %.1f cm/s\n"
      "  spin across the velocity median %.1f rad/s p90 %.1f rad/s\n",
      flights, 1e3 * median(pos), 1e3 * percentile(pos, 0.9),
      1e3 * *std::max_element(pos.begin(), pos.end()), 1e2 * median(vel),
      1e2 * percentile(vel, 0.9), 1e2 * *std::max_element(vel.begin(), vel.end()), median(spin),
      percentile(spin, 0.9));
  EXPECT_LT(median(pos), 2e-3);
  EXPECT_LT(percentile(pos, 0.9), 3e-3);
  EXPECT_LT(median(vel), 0.05);
  EXPECT_LT(percentile(vel, 0.9), 0.10);
  EXPECT_LT(median(spin), 5.0);
  EXPECT_LT(percentile(spin, 0.9), 10.0);
}

// NEES over a seeded suite: with the filter's model the truth's, the mean of eᵀP⁻¹e over N
// flights is a chi-square(9N)/N variable; its two-sided 99 % band, by the Wilson–Hilferty
// approximation, is 9·(1 − 2/(81N) ± 2.576·√(2/(81N)))³. Checked 20 ms before the bounce and
// 25 ms after it (5 frames on; at the very frame of a bounce the state is bimodal — bounced or
// not — and no Gaussian describes it).
struct Consistency {
  double before = 0.0, after = 0.0;          // mean NEES
  double vel_before = 0.0, vel_after = 0.0;  // median |Δv| [m/s]
};
Consistency consistency(FilterKind kind, int n, std::uint64_t seed) {
  Rng rng(seed);
  const world::CameraParams camera;
  Consistency c;
  std::vector<double> vb, va;
  for (int i = 0; i < n; ++i) {
    const Flight f = draw_flight(rng);
    const double t_before = std::floor((f.bounce_time - 0.02) * 200.0) / 200.0;
    const double t_after = std::floor((f.bounce_time + 0.025) * 200.0) / 200.0;
    // The same frames for both times (and for both kinds, from the same seed).
    const auto frames = world::take_frames(f.trajectory, f.sim, t_after, camera, rng);
    BallFilter filter(matched(kind));
    for (const auto& frame : frames) {
      if (frame.time_taken > t_before + 1e-9 && filter.time() <= t_before + 1e-9) {
        const Errors e = compare(filter.estimate_at(t_before), truth_at(f, t_before));
        c.before += e.nees / n;
        vb.push_back(e.velocity);
      }
      filter.add_frame(frame);
    }
    const Errors e = compare(filter.estimate_at(t_after), truth_at(f, t_after));
    c.after += e.nees / n;
    va.push_back(e.velocity);
  }
  c.vel_before = median(vb);
  c.vel_after = median(va);
  return c;
}

// Before the bounce the strict 99 % band holds. After it the errors are not Gaussian: the spin
// the flight could not reveal (along the velocity, still ~100 rad/s uncertain) passes through the
// contact's friction and rolling cap into the outgoing velocity, which 5 frames only begin to
// correct; the bulk is conservative (median NEES ≈ 6.6–7.0 against chi-square's 8.34) and the tail
// heavy, and the mean over seeds 31, 33, 34, 35 was 8.0, 10.6, 8.1, 8.5. So after the bounce the
// mean must lie within 25 % of 9 — consistent, but no tighter than the contact allows.
TEST(BallFilter, CovarianceIsConsistent) {
  const int n = 150;
  const Consistency c = consistency(FilterKind::kUnscented, n, 31);
  const double k = 2.0 / (81.0 * n);
  const double lo = 9.0 * std::pow(1.0 - k - 2.576 * std::sqrt(k), 3.0);
  const double hi = 9.0 * std::pow(1.0 - k + 2.576 * std::sqrt(k), 3.0);
  std::printf(
      "unscented: NEES mean over %d flights (99 %% band %.2f–%.2f): 20 ms before the "
      "bounce %.2f, 25 ms after %.2f\n",
      n, lo, hi, c.before, c.after);
  EXPECT_GT(c.before, lo);
  EXPECT_LT(c.before, hi);
  EXPECT_GT(c.after, 0.75 * 9.0);
  EXPECT_LT(c.after, 1.25 * 9.0);
}

// The measurement behind the default: the extended and the unscented prediction on the same
// flights and frames. Their errors are alike; the extended one is overconfident before the bounce
// (its linearisation drops the δω × δv term of Magnus while the spin is still unknown).
TEST(BallFilter, UnscentedIsTheConsistentOne) {
  const int n = 150;
  const Consistency ekf = consistency(FilterKind::kExtended, n, 31);
  const Consistency ukf = consistency(FilterKind::kUnscented, n, 31);
  std::printf(
      "extended:  NEES before %.2f after %.2f, |dv| median before %.1f after %.1f cm/s\n"
      "unscented: NEES before %.2f after %.2f, |dv| median before %.1f after %.1f cm/s\n",
      ekf.before, ekf.after, 1e2 * ekf.vel_before, 1e2 * ekf.vel_after, ukf.before, ukf.after,
      1e2 * ukf.vel_before, 1e2 * ukf.vel_after);
  EXPECT_LT(std::abs(ukf.before - 9.0), std::abs(ekf.before - 9.0));
  EXPECT_LT(ukf.vel_before, 1.2 * ekf.vel_before);
  EXPECT_LT(ukf.vel_after, 1.2 * ekf.vel_after);
}

// In a world whose coefficients vary (3 %, as in matches) the default filter's process noise
// keeps it from being overconfident: its mean NEES stays under the 9-dof band's top.
TEST(BallFilter, NotOverconfidentWhenTheWorldVaries) {
  Rng rng(41);
  const world::CameraParams camera;
  const int n = 60;
  double mean = 0.0;
  std::vector<double> vel;
  for (int i = 0; i < n; ++i) {
    const world::WorldCoefficients truth = world::vary({}, rng, 0.03);
    const Flight f = draw_flight(rng, truth);
    const Errors e = track(f, camera, FilterParams{}, f.bounce_time + 0.04, rng);
    mean += e.nees / n;
    vel.push_back(e.velocity);
  }
  const double k = 2.0 / (81.0 * n);
  const double hi = 9.0 * std::pow(1.0 - k + 2.576 * std::sqrt(k), 3.0);
  std::printf(
      "varied world (3 %%), %d flights: mean NEES %.2f (top %.2f), velocity median "
      "%.1f cm/s p90 %.1f cm/s\n",
      n, mean, hi, 1e2 * median(vel), 1e2 * percentile(vel, 0.9));
  EXPECT_LT(mean, hi);
  EXPECT_LT(median(vel), 0.08);
}

// Magnus acts only on spin across the velocity, and the velocity turns little over a drive, so
// the spin along the flight's mean velocity (the chord from where the ball left the racket to
// where it is) stays near its prior while the rest is learnt — the covariance must show it.
TEST(BallFilter, SpinAlongTheVelocityStaysUncertain) {
  Rng rng(51);
  const world::CameraParams camera;
  int drives = 0;
  for (int i = 0; i < 20; ++i) {
    const Flight f = draw_flight(rng);
    const double t = std::floor((f.bounce_time - 0.01) * 200.0) / 200.0;
    const Errors e = track(f, camera, FilterParams{}, t, rng);
    const Vec3 along = (truth_at(f, t).position - f.initial.position).normalized();
    const Vec3 side = along.cross(Vec3::UnitZ()).normalized();
    const Vec3 up = side.cross(along);
    const Eigen::Matrix3d pw = e.estimate.covariance.block<3, 3>(6, 6);
    const double var_along = along.dot(pw * along);
    const double var_across = std::max(side.dot(pw * side), up.dot(pw * up));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(pw);
    const double angle = std::acos(std::min(1.0, std::abs(eig.eigenvectors().col(2).dot(along))));
    // A drive: its velocity turns by less than ~25°. (Over a longer, higher arc the velocity turns
    // enough that Magnus reveals every component: no claim there.)
    if (f.bounce_time < 0.5) {
      ++drives;
      // The least known spin is the one along the mean velocity (within 15°).
      EXPECT_LT(angle, 15.0 * std::numbers::pi / 180.0) << "flight " << i;
      EXPECT_GT(var_along, 20.0 * var_across) << "flight " << i;
      EXPECT_LT(var_across, 10.0 * 10.0) << "flight " << i;  // across: within a few rad/s
    }
  }
  EXPECT_GE(drives, 5);
}

TEST(BallFilter, RetrodictsToJustAfterTheBounce) {
  Rng rng(61);
  const world::CameraParams camera;
  std::vector<double> vel;
  for (int i = 0; i < 20; ++i) {
    const Flight f = draw_flight(rng);
    const auto frames = world::take_frames(f.trajectory, f.sim, f.bounce_time + 0.04, camera, rng);
    BallFilter filter;
    for (const auto& frame : frames) filter.add_frame(frame);
    const Estimate e = filter.estimate_at(0.0);  // clamped to the bounce
    ASSERT_TRUE(e.bounce_time.has_value());
    EXPECT_DOUBLE_EQ(e.time, *e.bounce_time);
    EXPECT_NEAR(e.state.position.z(), 0.0, 3e-3);
    EXPECT_GT(e.state.velocity.z(), 0.0);
    vel.push_back((e.state.velocity - f.after_bounce.velocity).norm());
  }
  std::printf("just after the bounce (retrodicted from +40 ms): velocity median %.1f cm/s\n",
              1e2 * median(vel));
  EXPECT_LT(median(vel), 0.08);
}

// Before the bounce the filter predicts the state just after it; after, it retrodicts to it. In a
// world varied by 3 % (the table's e and μ too, which only frames after the bounce reveal) the
// retrodiction is the better.
TEST(BallFilter, EstimatesJustAfterTheBounceBeforeAndAfterIt) {
  Rng rng(65);
  std::vector<double> early, late;
  for (int i = 0; i < 30; ++i) {
    const Flight f = draw_flight(rng, world::vary({}, rng, 0.03));
    const auto frames = world::take_frames(f.trajectory, f.sim, f.bounce_time + 0.04, {}, rng);
    BallFilter filter;
    bool predicted = false;
    for (const auto& frame : frames) {
      if (!predicted && frame.time_taken > f.bounce_time - 0.03) {
        const auto ahead = filter.estimate_after_bounce();
        ASSERT_TRUE(ahead.has_value()) << "flight " << i;
        EXPECT_NEAR(ahead->time, f.bounce_time, 3e-3) << "flight " << i;
        EXPECT_EQ(ahead->state.position.z(), 0.0);
        EXPECT_GT(ahead->state.velocity.z(), 0.0);
        early.push_back((ahead->state.velocity - f.after_bounce.velocity).norm());
        predicted = true;
      }
      filter.add_frame(frame);
    }
    const auto after = filter.estimate_after_bounce();
    ASSERT_TRUE(after.has_value());
    EXPECT_EQ(to_vector(after->state), to_vector(filter.estimate_at(*after->bounce_time).state));
    late.push_back((after->state.velocity - f.after_bounce.velocity).norm());
  }
  std::printf(
      "just after the bounce: velocity median %.1f cm/s predicted 30 ms before it, "
      "%.1f cm/s retrodicted from 40 ms after\n",
      1e2 * median(early), 1e2 * median(late));
  EXPECT_LT(median(late), median(early));
  EXPECT_LT(median(early), 0.3);
}

// The estimate really comes from the frames: with σ = 1 cm instead of 2 mm (the filter told so)
// the velocity error after the bounce at least doubles (issue 16's check).
TEST(BallFilter, CoarserFramesWorseEstimate) {
  std::vector<double> fine, coarse;
  Rng rng(91);
  for (int i = 0; i < 40; ++i) {
    const Flight f = draw_flight(rng);
    FilterParams params;
    Rng frames_rng = rng;  // the same draws for both
    fine.push_back(
        track(f, {200.0, 0.002, 0.01}, params, f.bounce_time + 0.04, frames_rng).velocity);
    params.sigma = 0.01;
    coarse.push_back(track(f, {200.0, 0.01, 0.01}, params, f.bounce_time + 0.04, rng).velocity);
  }
  std::printf(
      "velocity error +40 ms after the bounce: median %.1f cm/s at σ = 2 mm, %.1f cm/s at "
      "σ = 1 cm\n",
      1e2 * median(fine), 1e2 * median(coarse));
  EXPECT_GT(median(coarse), 2.0 * median(fine));
}

TEST(BallFilter, SameFramesSameEstimate) {
  Rng a(71), b(71);
  const Flight fa = draw_flight(a);
  const Flight fb = draw_flight(b);
  const Errors ea = track(fa, world::CameraParams{}, FilterParams{}, fa.bounce_time + 0.03, a);
  const Errors eb = track(fb, world::CameraParams{}, FilterParams{}, fb.bounce_time + 0.03, b);
  EXPECT_EQ(to_vector(ea.estimate.state), to_vector(eb.estimate.state));
  EXPECT_EQ(ea.estimate.covariance, eb.estimate.covariance);
  EXPECT_GT(ea.estimate.covariance(0, 0), 0.0);
}

TEST(BallFilter, NotReadyBeforeItsFrames) {
  BallFilter filter;
  EXPECT_FALSE(filter.ready());
  EXPECT_FALSE(filter.estimate_at(0.0).valid);
  for (int k = 0; k < 4; ++k) {
    filter.add_frame({k / 200.0, k / 200.0 + 0.01, Vec3(0.0, 1.5 - 0.03 * k, 0.3)});
    EXPECT_FALSE(filter.ready());
  }
  filter.add_frame({4 / 200.0, 4 / 200.0 + 0.01, Vec3(0.0, 1.5 - 0.12, 0.3)});
  EXPECT_TRUE(filter.ready());
  EXPECT_TRUE(filter.estimate_at(0.05).valid);
  EXPECT_NEAR(filter.estimate().state.velocity.y(), -6.0, 0.3);
}

// The model-free alternative measured against the filter: a quadratic fitted per axis to the last
// `window` frames (no model, no spin), its velocity the derivative at the last frame.
Vec3 window_velocity(const std::vector<world::Frame>& frames, std::size_t window, double t) {
  const std::size_t n = std::min(window, frames.size());
  Eigen::MatrixXd a(n, 3);
  Eigen::MatrixXd y(n, 3);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& f = frames[frames.size() - n + i];
    const double s = f.time_taken - t;
    a.row(static_cast<Eigen::Index>(i)) << 1.0, s, s * s;
    y.row(static_cast<Eigen::Index>(i)) = f.position.transpose();
  }
  const Eigen::MatrixXd c = (a.transpose() * a).ldlt().solve(a.transpose() * y);
  return c.row(1).transpose();
}

TEST(BallFilter, BeatsASlidingWindowFit) {
  Rng rng(81);
  const world::CameraParams camera;
  std::vector<double> filtered, fit;
  for (int i = 0; i < 40; ++i) {
    const Flight f = draw_flight(rng);
    const double t = std::floor((f.bounce_time + 0.04) * 200.0) / 200.0;
    const auto frames = world::take_frames(f.trajectory, f.sim, t, camera, rng);
    BallFilter filter;
    for (const auto& frame : frames) filter.add_frame(frame);
    const physics::BallState truth = truth_at(f, t);
    filtered.push_back((filter.estimate_at(t).state.velocity - truth.velocity).norm());
    // Only the frames after the bounce: a window across it would fit two arcs as one.
    std::vector<world::Frame> after;
    for (const auto& frame : frames) {
      if (frame.time_taken > f.bounce_time) after.push_back(frame);
    }
    fit.push_back((window_velocity(after, 20, t) - truth.velocity).norm());
  }
  std::printf(
      "velocity error at +40 ms after the bounce: filter median %.1f cm/s p90 %.1f, "
      "window fit (quadratic, ≤ 20 frames after the bounce) median %.1f cm/s p90 %.1f\n",
      1e2 * median(filtered), 1e2 * percentile(filtered, 0.9), 1e2 * median(fit),
      1e2 * percentile(fit, 0.9));
  EXPECT_LT(median(filtered), 0.5 * median(fit));
}

}  // namespace
}  // namespace pingpong::perception

namespace pingpong::perception {
namespace {

// The mean alone (what the robot checks its swing against every frame) stays within the full
// estimate's uncertainty of its mean, before and after the bounce, and its next bounce is the
// predicted one.
TEST(BallFilter, TheMeanAloneFollowsTheEstimate) {
  Rng rng(71);
  for (int i = 0; i < 10; ++i) {
    const testing::Flight f = testing::draw_flight(rng, world::vary({}, rng, 0.03));
    const auto frames = world::take_frames(f.trajectory, f.sim, f.bounce_time - 0.05, {}, rng);
    BallFilter filter;
    for (const auto& frame : frames) filter.add_frame(frame);
    ASSERT_TRUE(filter.ready());
    const auto full = filter.estimate_after_bounce();
    const auto mean = filter.mean_after_next_bounce();
    ASSERT_TRUE(full && mean) << "flight " << i;
    EXPECT_NEAR(mean->first, full->time, 1e-3);
    // Not equal: the unscented mean averages sigma points through the bounce (far from linear
    // in the spin still in doubt), the mean alone flies one state through it. Within the
    // estimate's own velocity deviation.
    const double sd = std::sqrt(full->covariance.block<3, 3>(3, 3).trace());
    EXPECT_LT((mean->second.velocity - full->state.velocity).norm(), sd) << "flight " << i;
    std::optional<double> bounce;
    const physics::BallState later = filter.mean_at(f.bounce_time + 0.05, &bounce);
    ASSERT_TRUE(bounce.has_value());
    EXPECT_NEAR(*bounce, mean->first, 1e-9);
    const physics::BallState at_full = filter.estimate_at(f.bounce_time + 0.05).state;
    EXPECT_LT((later.position - at_full.position).norm(), 0.005);
    EXPECT_EQ(to_vector(filter.mean_at(filter.time() - 1.0)), to_vector(filter.estimate().state));
  }
}

}  // namespace
}  // namespace pingpong::perception

namespace pingpong::perception {
namespace {

// The filter keeps the mean's next bounce until its next frame (both questions a robot asks
// every frame start with that search). Asked after every frame, with both horizons, it answers
// bit for bit what a filter given the same frames and asked once answers: never a bounce found
// for an earlier frame or another horizon.
TEST(BallFilter, TheNextBounceKeptForAFrameIsThatFramesOwn) {
  Rng rng(72);
  for (int i = 0; i < 3; ++i) {
    const testing::Flight f = testing::draw_flight(rng, world::vary({}, rng, 0.03));
    const auto frames = world::take_frames(f.trajectory, f.sim, f.bounce_time - 0.02, {}, rng);
    BallFilter asked;
    int compared = 0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      asked.add_frame(frames[k]);
      if (!asked.ready()) continue;
      for (const double horizon : {1.0, 0.4}) {
        BallFilter fresh, fresh_estimate;
        for (std::size_t j = 0; j <= k; ++j) {
          fresh.add_frame(frames[j]);
          fresh_estimate.add_frame(frames[j]);
        }
        const auto mean = asked.mean_after_next_bounce(horizon);
        const auto expected = fresh.mean_after_next_bounce(horizon);
        ASSERT_EQ(mean.has_value(), expected.has_value()) << "flight " << i << " frame " << k;
        const auto estimate = asked.estimate_after_bounce(horizon);
        const auto expected_estimate = fresh_estimate.estimate_after_bounce(horizon);
        ASSERT_EQ(estimate.has_value(), expected_estimate.has_value());
        if (mean) {
          EXPECT_EQ(mean->first, expected->first) << "flight " << i << " frame " << k;
          EXPECT_EQ(to_vector(mean->second), to_vector(expected->second));
          ++compared;
        }
        if (estimate) {
          EXPECT_EQ(estimate->time, expected_estimate->time);
          EXPECT_EQ(to_vector(estimate->state), to_vector(expected_estimate->state));
          EXPECT_EQ(estimate->covariance, expected_estimate->covariance);
        }
      }
    }
    EXPECT_GT(compared, 20) << "flight " << i;
  }
}

}  // namespace
}  // namespace pingpong::perception

namespace pingpong::perception {
namespace {

// The forecasts' coarser steps (the robot's filter: 5 ms in flight between frames, 50 ms for the
// forecasts to the bounce) against the same forecasts at 5 ms, from 30 flights' frames 0.4 s and
// 0.1 s before their bounce: the bounce's time, the mean and the estimate just after it, and the
// estimate's spread (position and velocity), all far inside the camera's 2 mm.
TEST(BallFilter, TheForecastsCoarserStepsStayFarWithinTheCamerasNoise) {
  Rng rng(73);
  FilterParams fine;
  fine.step = 0.005;
  FilterParams coarse = fine;
  coarse.forecast_step = 0.05;
  double dt = 0.0, dp = 0.0, dv = 0.0, dsd = 0.0;
  int compared = 0;
  for (int i = 0; i < 30; ++i) {
    const testing::Flight f = testing::draw_flight(rng, world::vary({}, rng, 0.03));
    for (const double before : {0.4, 0.1}) {
      if (f.bounce_time - before < 0.05) continue;
      const auto frames =
          world::take_frames(f.trajectory, f.sim, f.bounce_time - before, {}, rng);
      BallFilter a(fine), b(coarse);
      for (const auto& frame : frames) {
        a.add_frame(frame);
        b.add_frame(frame);
      }
      if (!a.ready()) continue;
      const auto ma = a.mean_after_next_bounce(), mb = b.mean_after_next_bounce();
      const auto ea = a.estimate_after_bounce(), eb = b.estimate_after_bounce();
      ASSERT_EQ(ma.has_value(), mb.has_value()) << "flight " << i;
      ASSERT_EQ(ea.has_value(), eb.has_value()) << "flight " << i;
      if (!ma || !ea) continue;
      dt = std::max({dt, std::abs(ma->first - mb->first), std::abs(ea->time - eb->time)});
      dp = std::max({dp, (ma->second.position - mb->second.position).norm(),
                     (ea->state.position - eb->state.position).norm()});
      dv = std::max({dv, (ma->second.velocity - mb->second.velocity).norm(),
                     (ea->state.velocity - eb->state.velocity).norm()});
      const Vec9 sa = ea->covariance.diagonal().cwiseSqrt();
      const Vec9 sb = eb->covariance.diagonal().cwiseSqrt();
      dsd = std::max(dsd, (sa - sb).head<6>().cwiseAbs().maxCoeff());
      ++compared;
    }
  }
  std::printf(
      "forecasts at 50 ms vs 5 ms steps, %d: bounce time %.2g s, position %.2g m, "
      "velocity %.2g m/s, standard deviation %.2g\n",
      compared, dt, dp, dv, dsd);
  // Measured: 1.7e-7 s, 1.1e-6 m, 1.7e-6 m/s, 2.7e-7 (m, m/s) over 38 forecasts (at 20 ms steps:
  // 4.2e-9 s, 2.7e-8 m, 4.0e-8 m/s, 8.5e-9). The bounds: a hundredth of the camera's 2 mm and
  // of the filter's velocity error (~1 cm/s), a microsecond.
  EXPECT_GT(compared, 30);
  EXPECT_GT(dp, 0.0);  // the coarser step is in force
  EXPECT_LT(dt, 1e-6);
  EXPECT_LT(dp, 2e-5);
  EXPECT_LT(dv, 1e-4);
  EXPECT_LT(dsd, 1e-5);
}

}  // namespace
}  // namespace pingpong::perception
