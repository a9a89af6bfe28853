// The paper's robot plans bit for bit as before the wrist (issue 15): 160 requests (both presets,
// five balls, four targets; plain, with objectives including the sensitivity, with a racket state
// for rule 5 and the motion, and with compensation) against the plans the code made before the
// strike vector grew to six components (paper_golden.inc, from commit efbedc8); the compensated
// ones to within the world integrator's change (issue 17).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/planner/strike_planner.hpp"

namespace pingpong::planner {
namespace {

constexpr std::array<const char*, 160> kGolden = {
#include "tests/engine/planner/paper_golden.inc"
};

std::string line_of(const StrikePlan& p) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%d %a %a %a %a %a %a %ld %d", p.feasible ? 1 : 0, p.strike[0],
                p.strike[1], p.strike[2], p.strike[3], p.outcome.cost, p.outcome.landing.x(),
                p.evaluations, p.motion ? p.motion->axes[0].count : 0);
  return buf;
}

// The compensated plans fly the world model, whose integrator issue 17 changed (adaptive
// Dormand–Prince with dense output for the fixed 1 ms RK4; both within 1e-6 m of a tight
// reference, so they differ by ~1e-7 m). Measured at that change over these 40: 36 the same
// strike to 1e-5 and the same number of evaluations; 4 ended their compensation an iteration
// sooner or later (±2 % of the evaluations), one of them (request 79) at a strike 3 cm/s away
// with an 8 % higher cost. So: the same feasibility always, nearly all the same strike, none far.
struct Closeness {
  int compared = 0, same_strike = 0;
};

void expect_close(const std::string& got, const std::string& want, std::size_t i, Closeness* c) {
  int gf = 0, wf = 0;
  double g[6], w[6];
  long ge = 0, we = 0;
  int gm = 0, wm = 0;
  ASSERT_EQ(std::sscanf(got.c_str(), "%d %la %la %la %la %la %la %ld %d", &gf, &g[0], &g[1], &g[2],
                        &g[3], &g[4], &g[5], &ge, &gm), 9);
  ASSERT_EQ(std::sscanf(want.c_str(), "%d %la %la %la %la %la %la %ld %d", &wf, &w[0], &w[1],
                        &w[2], &w[3], &w[4], &w[5], &we, &wm), 9);
  ++c->compared;
  EXPECT_EQ(gf, wf) << "request " << i;
  EXPECT_NEAR(static_cast<double>(ge), static_cast<double>(we), 0.03 * static_cast<double>(we))
      << "request " << i;
  bool same = ge == we;
  for (int k = 0; k < 4; ++k) {
    same = same && std::abs(g[k] - w[k]) <= 1e-5 * std::max(1.0, std::abs(w[k]));
    EXPECT_NEAR(g[k], w[k], 0.05 * std::max(1.0, std::abs(w[k]))) << "request " << i << " p" << k;
  }
  EXPECT_NEAR(g[4], w[4], 0.1 * std::abs(w[4]) + 1e-9) << "request " << i << " cost";
  EXPECT_NEAR(g[5], w[5], 0.02) << "request " << i << " landing x";
  if (same) ++c->same_strike;
}

TEST(PaperGolden, PlansAreBitForBitThoseBeforeTheWrist) {
  const StrikeModel model;  // the paper's robot
  const double balls[][9] = {
      {-0.2, -0.4, 0.0, 0.5, -5.0, 4.0, 10.0, 10.0, 10.0},
      {0.1, -0.6, 0.0, -0.3, -4.0, 3.0, 0.0, 0.0, 0.0},
      {0.3, -0.5, 0.0, -0.8, -4.5, 3.5, -30.0, 5.0, 20.0},
      {-0.4, -0.7, 0.0, 0.6, -3.5, 2.5, 40.0, -10.0, -15.0},
      {0.0, -0.3, 0.0, 0.0, -6.0, 4.5, 0.0, 80.0, 0.0},
  };
  const double targets[][2] = {{0.0, 0.8}, {0.5, 1.1}, {-0.6, 0.4}, {0.7, 1.3}};
  std::size_t i = 0;
  Closeness close;
  for (int preset = 0; preset < 2; ++preset) {
    for (const auto& b : balls) {
      for (const auto& t : targets) {
        for (int variant = 0; variant < 4; ++variant) {
          PlanRequest r;
          r.ball.position = Vec3(b[0], b[1], b[2]);
          r.ball.velocity = Vec3(b[3], b[4], b[5]);
          r.ball.spin = Vec3(b[6], b[7], b[8]);
          r.target = Vec2(t[0], t[1]);
          r.options = preset_options(preset ? Preset::kDefault : Preset::kPaper);
          r.options.seed = 7;
          if (variant == 1) {
            r.objectives = {{Quantity::kLandingSpeed, Goal::kMax, 0.5},
                            {Quantity::kSensitivity, Goal::kMin, 1.0}};
          }
          if (variant >= 2) {
            RobotStart s;
            s.racket.position = model.robot.ready;
            s.lead_time = 0.3;
            r.robot = s;
          }
          if (variant == 3) r.options.compensate = true;
          const StrikePlan plan = plan_strike(model, r);
          ASSERT_LT(i, kGolden.size());
          if (variant == 3) {
            expect_close(line_of(plan), kGolden[i], i, &close);
          } else {
            EXPECT_EQ(line_of(plan), kGolden[i]) << "request " << i;
          }
          EXPECT_EQ(plan.strike[4], 0.0);
          EXPECT_EQ(plan.strike[5], 0.0);
          ++i;
        }
      }
    }
  }
  EXPECT_EQ(i, kGolden.size());
  EXPECT_EQ(close.compared, 40);
  EXPECT_GE(close.same_strike, 34) << "of 40 compensated plans the same strike";
}

}  // namespace
}  // namespace pingpong::planner
