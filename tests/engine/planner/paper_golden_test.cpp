// The paper's robot plans bit for bit as before the wrist (issue 15): 160 requests (both presets,
// five balls, four targets; plain, with objectives including the sensitivity, with a racket state
// for rule 5 and the motion, and with compensation) against the plans the code made before the
// strike vector grew to six components (paper_golden.inc, from commit efbedc8).
#include <gtest/gtest.h>

#include <array>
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
          EXPECT_EQ(line_of(plan), kGolden[i]) << "request " << i;
          EXPECT_EQ(plan.strike[4], 0.0);
          EXPECT_EQ(plan.strike[5], 0.0);
          ++i;
        }
      }
    }
  }
  EXPECT_EQ(i, kGolden.size());
}

}  // namespace
}  // namespace pingpong::planner
