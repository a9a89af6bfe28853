// Tests of the contact rule (MODEL §4): engine/physics/contact.{hpp,cpp}. The racket case is
// checked against the paper's eqs. (8)–(22) written out component by component, with
// MODEL §4's corrections; the table case against the same rule written out for n = ẑ.
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include "engine/physics/contact.hpp"
#include "engine/physics/types.hpp"
#include "tests/engine/physics/eigen_matchers.hpp"

namespace pingpong::physics {
namespace {

using pingpong::testing::CompareMatrices;

BallState ball(Vec3 v, Vec3 w, Vec3 p = Vec3(0.1, -1.0, 0.3)) {
  BallState b;
  b.position = p;
  b.velocity = v;
  b.spin = w;
  return b;
}

// A reproducible uniform draw (std::uniform_real_distribution is not specified bit for bit).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : gen_(seed) {}
  double operator()(double lo, double hi) {
    const double u = static_cast<double>(gen_() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }
  Vec3 vec(double lo, double hi) { return {(*this)(lo, hi), (*this)(lo, hi), (*this)(lo, hi)}; }

 private:
  std::mt19937_64 gen_;
};

// The paper's racket rebound, eqs. (8)–(22), for a racket normal to y moving at `vr`, with
// MODEL §4's corrections: (10) v_fy = −e·v_iy; (16) v_iz for v_zx; (19)–(20) factor 3/(2r).
// No rolling cap: valid only where μ·Δv_yb < (2/5)|slip|.
BallState paper_racket(const BallState& in, const Vec3& vr, double e, double mu, double r) {
  const double v_iy = in.velocity.y() - vr.y();  // (8)
  const double v_fy = -e * v_iy;                 // (10), corrected
  const double dv_yb = v_fy - v_iy;              // (11)
  const double v_ix = in.velocity.x() - vr.x();  // (13)
  const double v_iz = in.velocity.z() - vr.z();
  const double wx = in.spin.x(), wy = in.spin.y(), wz = in.spin.z();
  const double sx = v_ix + r * wz, sz = v_iz - r * wx;
  const double norm = std::sqrt(sx * sx + sz * sz);
  const double dv_xb = -dv_yb * mu * sx / norm;  // (17)
  const double dv_zb = -dv_yb * mu * sz / norm;  // (18)
  const double k = 3.0 / (2.0 * r);
  BallState out = in;
  out.velocity = in.velocity + Vec3(dv_xb, dv_yb, dv_zb);                     // (22)
  out.spin = Vec3(wx - k * dv_zb, wy + 0.0, wz + k * dv_xb);                  // (19)–(21)
  return out;
}

// The same rule for the table (n = ẑ, at rest): slip (v_x − r ω_y, v_y + r ω_x),
// Δω_x = +(3/(2r)) Δv_y, Δω_y = −(3/(2r)) Δv_x, Δω_z = 0.
BallState paper_table(const BallState& in, double e, double mu, double r) {
  const double vz = in.velocity.z();
  const double dvz = -(1.0 + e) * vz;
  const double wx = in.spin.x(), wy = in.spin.y(), wz = in.spin.z();
  const double sx = in.velocity.x() - r * wy, sy = in.velocity.y() + r * wx;
  const double norm = std::hypot(sx, sy);
  const double dvx = -dvz * mu * sx / norm, dvy = -dvz * mu * sy / norm;
  const double k = 3.0 / (2.0 * r);
  BallState out = in;
  out.velocity = in.velocity + Vec3(dvx, dvy, dvz);
  out.spin = Vec3(wx + k * dvy, wy - k * dvx, wz);
  return out;
}

// Slip velocity of the contact point relative to the surface (MODEL §4).
Vec3 slip(const BallState& b, const Vec3& n, const Vec3& u, double r) {
  const Vec3 w = b.velocity - u;
  return (w - w.dot(n) * n) + b.spin.cross(-r * n);
}

double normal_impulse(const BallState& b, const Vec3& n, const Vec3& u, double e) {
  return -(1.0 + e) * (b.velocity - u).dot(n);
}

// Kinetic energy per unit mass in the surface's frame, ½|w|² + ½(I/m)|ω|², I = (2/3) m r².
double energy(const BallState& b, const Vec3& u, double r) {
  return 0.5 * (b.velocity - u).squaredNorm() + 0.5 * (2.0 / 3.0) * r * r * b.spin.squaredNorm();
}

// ---------------------------------------------------------------------------------------------
// 3. The paper's equations.

TEST(RacketContact, ReproducesThePaperInTheUncappedRegime) {
  const ContactParams params = kRacketContact;
  const double r = params.ball_radius;
  struct Case {
    BallState b;
    Vec3 racket;
  };
  // Hand-picked: a moving racket, approaching ball, slip large enough that μ·Δvn < 0.4|s|.
  const Case picked[] = {
      {ball({1.0, -3.0, 0.5}, {-100.0, 20.0, 50.0}), {0.3, 1.5, -2.0}},
      {ball({-0.5, -4.0, 2.0}, {-150.0, -150.0, 150.0}), {-1.5, 0.5, 1.0}},
      {ball({0.0, -2.0, 3.0}, {0.0, 0.0, 0.0}), {0.0, 0.0, -1.0}},      // no spin, racket moving
      {ball({2.0, 1.0, 0.0}, {0.0, 40.0, 0.0}), {0.0, 2.5, 0.0}},       // racket catches the ball
  };
  int checked = 0;
  auto check = [&](const BallState& b, const Vec3& u) {
    const double dvn = normal_impulse(b, Vec3::UnitY(), u, params.restitution);
    const Vec3 s = slip(b, Vec3::UnitY(), u, r);
    if (!(dvn > 0.0) || !(params.friction * dvn < 0.4 * s.norm())) return false;
    const auto got = racket_contact(b, u, params);
    EXPECT_TRUE(got.has_value());
    if (!got) return false;
    const BallState want = paper_racket(b, u, params.restitution, params.friction, r);
    EXPECT_TRUE(CompareMatrices(got->velocity, want.velocity, 1e-12));
    EXPECT_TRUE(CompareMatrices(got->spin, want.spin, 1e-9));
    EXPECT_EQ(got->position, b.position) << "contact is an impulse";
    // v_fy relative = −e·v_iy, Δω_y = 0.
    EXPECT_NEAR(got->velocity.y() - u.y(), -params.restitution * (b.velocity.y() - u.y()), 1e-12);
    EXPECT_EQ(got->spin.y(), b.spin.y());
    return true;
  };
  for (const auto& c : picked) {
    SCOPED_TRACE(::testing::Message() << "v = " << c.b.velocity.transpose()
                                      << ", racket = " << c.racket.transpose());
    EXPECT_TRUE(check(c.b, c.racket)) << "hand-picked case must be uncapped and in contact";
  }
  Draw draw(20261213);
  for (int i = 0; i < 2000; ++i) {
    const BallState b = ball(draw.vec(-6.0, 6.0), draw.vec(-200.0, 200.0));
    const Vec3 u = draw.vec(-4.0, 4.0);
    SCOPED_TRACE(i);
    if (check(b, u)) ++checked;
  }
  EXPECT_GT(checked, 200) << "too few random cases in the uncapped regime";
}

TEST(TableContact, ReproducesTheRuleForTheTableInTheUncappedRegime) {
  const ContactParams params = kTableContact;
  const double r = params.ball_radius;
  int checked = 0;
  Draw draw(7);
  for (int i = 0; i < 2000; ++i) {
    BallState b = ball(draw.vec(-6.0, 6.0), draw.vec(-200.0, 200.0), Vec3(0.2, 0.5, 0.0));
    b.velocity.z() = -std::abs(b.velocity.z());
    const double dvn = normal_impulse(b, Vec3::UnitZ(), Vec3::Zero(), params.restitution);
    const Vec3 s = slip(b, Vec3::UnitZ(), Vec3::Zero(), r);
    if (!(dvn > 0.0) || !(params.friction * dvn < 0.4 * s.norm())) continue;
    ++checked;
    SCOPED_TRACE(i);
    const auto got = table_contact(b, params);
    ASSERT_TRUE(got);
    const BallState want = paper_table(b, params.restitution, params.friction, r);
    EXPECT_TRUE(CompareMatrices(got->velocity, want.velocity, 1e-12));
    EXPECT_TRUE(CompareMatrices(got->spin, want.spin, 1e-9));
    EXPECT_NEAR(got->velocity.z(), -params.restitution * b.velocity.z(), 1e-12);
    EXPECT_EQ(got->spin.z(), b.spin.z());
  }
  EXPECT_GT(checked, 200);
  // One by hand: v = (1, 4, −3), no spin. Δvn = 1.9·3 = 5.7; slip (1, 4), |s| = √17;
  // μΔvn = 1.425 < 0.4√17 = 1.649: uncapped. Δvt = −1.425·(1, 4)/√17.
  const auto got = table_contact(ball({1.0, 4.0, -3.0}, Vec3::Zero()));
  ASSERT_TRUE(got);
  const double k = 1.425 / std::sqrt(17.0);
  EXPECT_TRUE(CompareMatrices(got->velocity, Vec3(1.0 - k, 4.0 - 4.0 * k, 2.7), 1e-12));
  EXPECT_TRUE(CompareMatrices(got->spin, Vec3(75.0 * (-4.0 * k), -75.0 * (-k), 0.0), 1e-9));
}

TEST(Contact, DefaultsAreModelSection4) {
  EXPECT_EQ(kRacketContact.restitution, 0.8);
  EXPECT_EQ(kRacketContact.friction, 0.2);
  EXPECT_EQ(kTableContact.restitution, 0.90);
  EXPECT_EQ(kTableContact.friction, 0.25);
  EXPECT_EQ(kRacketContact.ball_radius, 0.02);
  EXPECT_TRUE(kRacketContact.rolling_cap);
  EXPECT_TRUE(kTableContact.rolling_cap);
  // racket_contact and table_contact are apply_contact with n = ŷ (moving) and n = ẑ (at rest).
  const BallState b = ball({0.5, -3.0, -2.0}, {30.0, -60.0, 90.0});
  const Vec3 u(0.5, 2.0, 1.0);
  const auto a = racket_contact(b, u);
  const auto a2 = apply_contact(b, Vec3::UnitY(), u, kRacketContact);
  ASSERT_TRUE(a && a2);
  EXPECT_EQ(a->velocity, a2->velocity);
  EXPECT_EQ(a->spin, a2->spin);
  const auto t = table_contact(b);
  const auto t2 = apply_contact(b, Vec3::UnitZ(), Vec3::Zero(), kTableContact);
  ASSERT_TRUE(t && t2);
  EXPECT_EQ(t->velocity, t2->velocity);
  EXPECT_EQ(t->spin, t2->spin);
}

// ---------------------------------------------------------------------------------------------
// 4. No energy is created.

TEST(Contact, NeverAddsEnergyWithTheCap) {
  Draw draw(42);
  for (const bool table : {false, true}) {
    const ContactParams params = table ? kTableContact : kRacketContact;
    const Vec3 n = table ? Vec3::UnitZ() : Vec3::UnitY();
    int contacts = 0, capped = 0;
    for (int i = 0; i < 5000; ++i) {
      const BallState b = ball(draw.vec(-8.0, 8.0), draw.vec(-300.0, 300.0));
      const Vec3 u = table ? Vec3::Zero() : draw.vec(-4.0, 4.0);
      const auto out = apply_contact(b, n, u, params);
      if (!out) continue;
      ++contacts;
      const double dvn = normal_impulse(b, n, u, params.restitution);
      if (params.friction * dvn >= 0.4 * slip(b, n, u, params.ball_radius).norm()) ++capped;
      const double before = energy(b, u, params.ball_radius);
      const double after = energy(*out, u, params.ball_radius);
      ASSERT_LE(after, before * (1.0 + 1e-14)) << (table ? "table" : "racket") << " case " << i;
    }
    EXPECT_GT(contacts, 2000);
    EXPECT_GT(capped, 200) << "the cap must engage in a good share of the cases";
    EXPECT_LT(capped, contacts - 200) << "and not engage in a good share";
  }
}

// Without the cap, friction μ·Δvn ≤ 0.8|s| still dissipates (the slip at most reverses to its
// own size: ΔE/m = k·(5k/4 − |s|) with k = μ·Δvn ≤ 0.8|s|). Beyond that the paper's uncapped
// rule creates energy, which is why MODEL §4 caps it.
TEST(Contact, WithoutTheCapDissipatesUnlessFrictionOvershoots) {
  Draw draw(43);
  int dissipative = 0, overshooting = 0;
  for (const bool table : {false, true}) {
    ContactParams params = table ? kTableContact : kRacketContact;
    params.rolling_cap = false;
    const Vec3 n = table ? Vec3::UnitZ() : Vec3::UnitY();
    for (int i = 0; i < 5000; ++i) {
      const BallState b = ball(draw.vec(-8.0, 8.0), draw.vec(-300.0, 300.0));
      const Vec3 u = table ? Vec3::Zero() : draw.vec(-4.0, 4.0);
      const auto out = apply_contact(b, n, u, params);
      if (!out) continue;
      const double k = params.friction * normal_impulse(b, n, u, params.restitution);
      const double s = slip(b, n, u, params.ball_radius).norm();
      const double before = energy(b, u, params.ball_radius);
      const double after = energy(*out, u, params.ball_radius);
      if (k <= 0.8 * s) {
        ++dissipative;
        ASSERT_LE(after, before * (1.0 + 1e-14)) << (table ? "table" : "racket") << " case " << i;
      } else {
        ++overshooting;
      }
    }
  }
  EXPECT_GT(dissipative, 2000);
  EXPECT_GT(overshooting, 100);
  // A concrete overshoot: a fast ball straight down with almost no slip. The uncapped rule
  // adds energy; the capped rule does not.
  ContactParams uncapped = kTableContact;
  uncapped.rolling_cap = false;
  const BallState b = ball({0.05, 0.0, -6.0}, Vec3::Zero());
  const auto free_out = apply_contact(b, Vec3::UnitZ(), Vec3::Zero(), uncapped);
  const auto capped_out = apply_contact(b, Vec3::UnitZ(), Vec3::Zero(), kTableContact);
  ASSERT_TRUE(free_out && capped_out);
  const double r = kTableContact.ball_radius;
  // Tangential + spin energy: before ½·0.05²; uncapped the x speed reverses to well beyond it.
  const auto tangential = [r](const BallState& s) {
    return 0.5 * s.velocity.head<2>().squaredNorm() + (1.0 / 3.0) * r * r * s.spin.squaredNorm();
  };
  EXPECT_GT(tangential(*free_out), tangential(b));
  EXPECT_LE(tangential(*capped_out), tangential(b));
}

// ---------------------------------------------------------------------------------------------
// 5. The rolling cap.

TEST(Contact, RollingCapStopsTheSlipExactly) {
  Draw draw(5);
  int engaged = 0, free_slip = 0;
  for (const bool table : {false, true}) {
    const ContactParams params = table ? kTableContact : kRacketContact;
    const Vec3 n = table ? Vec3::UnitZ() : Vec3::UnitY();
    const double r = params.ball_radius;
    for (int i = 0; i < 5000; ++i) {
      const BallState b = ball(draw.vec(-8.0, 8.0), draw.vec(-300.0, 300.0));
      const Vec3 u = table ? Vec3::Zero() : draw.vec(-4.0, 4.0);
      const auto out = apply_contact(b, n, u, params);
      if (!out) continue;
      SCOPED_TRACE(::testing::Message() << (table ? "table" : "racket") << " case " << i);
      const Vec3 s = slip(b, n, u, r);
      const Vec3 s_after = slip(*out, n, u, r);
      const double k = params.friction * normal_impulse(b, n, u, params.restitution);
      EXPECT_NEAR(s_after.dot(n), 0.0, 1e-12) << "slip stays in the surface";
      if (k >= 0.4 * s.norm()) {
        ++engaged;
        ASSERT_LE(s_after.norm(), 1e-12) << "the ball leaves rolling";
        // Rolling: the tangential impulse is (2/5)|s|, less than μ·Δvn.
        const Vec3 dvt = (out->velocity - b.velocity) - (out->velocity - b.velocity).dot(n) * n;
        EXPECT_NEAR(dvt.norm(), 0.4 * s.norm(), 1e-12);
      } else {
        ++free_slip;
        // Same direction, shrunk by (5/2)·μ·Δvn.
        EXPECT_GT(s_after.dot(s), 0.0);
        EXPECT_TRUE(CompareMatrices(s_after, s * (1.0 - 2.5 * k / s.norm()), 1e-10));
        EXPECT_LT(s_after.norm(), s.norm());
      }
    }
  }
  EXPECT_GT(engaged, 500);
  EXPECT_GT(free_slip, 500);
}

TEST(Contact, WithoutTheCapFrictionReversesTheSlip) {
  // A topspin ball landing steeply: slip (v_y + r ω_x) small, normal impulse large.
  ContactParams uncapped = kTableContact;
  uncapped.rolling_cap = false;
  const double r = uncapped.ball_radius;
  const BallState b = ball({0.0, 3.0, -5.0}, {-120.0, 0.0, 0.0});  // slip = 3 − 2.4 = 0.6 m/s
  const Vec3 s = slip(b, Vec3::UnitZ(), Vec3::Zero(), r);
  ASSERT_NEAR(s.y(), 0.6, 1e-12);
  const double k = uncapped.friction * normal_impulse(b, Vec3::UnitZ(), Vec3::Zero(), 0.9);
  ASSERT_GT(k, 0.4 * s.norm());  // 0.25·9.5 = 2.375 > 0.24
  const auto free_out = apply_contact(b, Vec3::UnitZ(), Vec3::Zero(), uncapped);
  const auto capped_out = table_contact(b);
  ASSERT_TRUE(free_out && capped_out);
  const Vec3 s_free = slip(*free_out, Vec3::UnitZ(), Vec3::Zero(), r);
  const Vec3 s_capped = slip(*capped_out, Vec3::UnitZ(), Vec3::Zero(), r);
  EXPECT_LT(s_free.dot(s), 0.0) << "uncapped friction reverses the slip";
  EXPECT_NEAR(s_free.y(), 0.6 - 2.5 * k, 1e-12);
  EXPECT_LE(s_capped.norm(), 1e-12) << "the cap leaves it rolling";
  // Paper's rule, uncapped, is what the engine does with rolling_cap = false.
  const BallState want = paper_table(b, 0.9, 0.25, r);
  EXPECT_TRUE(CompareMatrices(free_out->velocity, want.velocity, 1e-12));
  EXPECT_TRUE(CompareMatrices(free_out->spin, want.spin, 1e-9));
}

TEST(Contact, ZeroSlipGivesNoTangentialImpulse) {
  // A ball rolling onto the table: slip exactly zero (v_y + r ω_x = 0).
  const BallState b = ball({0.0, 2.0, -3.0}, {-100.0, 0.0, 7.0});
  const auto out = table_contact(b);
  ASSERT_TRUE(out);
  EXPECT_TRUE(CompareMatrices(out->velocity, Vec3(0.0, 2.0, 2.7), 1e-12));
  EXPECT_TRUE(CompareMatrices(out->spin, b.spin, 1e-12));
}

// ---------------------------------------------------------------------------------------------
// 6. No contact unless approaching.

TEST(Contact, NoContactWhenTheBallRecedesOrSlides) {
  // Table: moving up, or exactly tangential.
  EXPECT_FALSE(table_contact(ball({1.0, 2.0, 0.5}, {10.0, 0.0, 0.0})));
  EXPECT_FALSE(table_contact(ball({1.0, 2.0, 0.0}, {10.0, 0.0, 0.0})));
  EXPECT_TRUE(table_contact(ball({1.0, 2.0, -1e-9}, {10.0, 0.0, 0.0})));
  // Racket: what counts is the relative velocity. A ball moving towards the robot (−y)
  // meets a racket moving +y; a ball moving +y faster than the racket does not.
  EXPECT_TRUE(racket_contact(ball({0.0, -3.0, 1.0}, Vec3::Zero()), {0.0, 1.0, 0.0}));
  EXPECT_FALSE(racket_contact(ball({0.0, 3.0, 1.0}, Vec3::Zero()), {0.0, 1.0, 0.0}));
  EXPECT_FALSE(racket_contact(ball({0.0, 1.0, 1.0}, Vec3::Zero()), {0.0, 1.0, 0.0}));
  // A racket moving faster than a ball that flies the same way catches it.
  EXPECT_TRUE(racket_contact(ball({0.0, 2.0, 1.0}, Vec3::Zero()), {0.0, 3.0, 0.0}));
  // A racket pulled back faster than the ball approaches never touches it.
  EXPECT_FALSE(racket_contact(ball({0.0, -2.0, 1.0}, Vec3::Zero()), {0.0, -3.0, 0.0}));
  // Tangential racket motion alone does not make contact.
  EXPECT_FALSE(racket_contact(ball({0.0, 0.0, 1.0}, Vec3::Zero()), {2.0, 0.0, -2.0}));
}

TEST(Contact, RestitutionOnlyWithoutFriction) {
  ContactParams frictionless = kRacketContact;
  frictionless.friction = 0.0;
  const BallState b = ball({1.0, -4.0, 2.0}, {50.0, -20.0, 80.0});
  const Vec3 u(0.5, 1.5, -0.5);
  const auto out = racket_contact(b, u, frictionless);
  ASSERT_TRUE(out);
  // Only the normal component changes: w_y' = −e·w_y.
  EXPECT_TRUE(CompareMatrices(out->velocity, Vec3(1.0, 1.5 + 0.8 * 5.5, 2.0), 1e-12));
  EXPECT_TRUE(CompareMatrices(out->spin, b.spin, 0.0));
}

}  // namespace
}  // namespace pingpong::physics
