// The paper's robot plans bit for bit as the snapshot in paper_golden.inc: 160 requests (both
// presets, five balls, four targets; plain, with objectives including the sensitivity, with a
// racket state for rule 5 and the motion, and with compensation), a guard for refactors.
//
// History. The snapshot was first made at efbedc8, before the wrist (issue 15), and the wrist
// kept all 160 bit for bit. Issue 17 changed the numbers on purpose: the linear flight is
// evaluated by its Taylor polynomial (within 1e-12 m of the closed form) and the world by an
// adaptive integrator, so the swarms' comparisons see costs that differ in their last bits and
// some swarms walk elsewhere. Measured against the efbedc8 snapshot at that change: the same
// feasibility for all 160. Of the 120 plain plans, 77 the same strike to 1e-5; of the other 43,
// 38 the same cost to 0.1 mm, 4 a higher cost (by 1.2–2.9 mm) and 1 a lower one (1.1 mm). Of
// the 40 compensated plans, 23 the same strike; of the other 17, 11 the same cost to 0.1 mm,
// 4 lower (by 1.9–32 mm) and 2 higher (5 and 17 mm). Every cost that moved by more than 0.1 mm
// is a default-preset plan's;
// the accuracy figures of bench/planner_bench did not drop (docs/benchmarks.md). The snapshot
// was then made again from this code. Later in issue 17 the sensitivity's finite differences
// solved their landings to 1e-12 s from the unperturbed one (the base included) instead of the
// bracketed solve's 1e-10 s: the 40 plans with a sensitivity term moved (the same feasibility
// for all 40, 36 the same strike to 1e-5, 37 the same cost to 0.1 mm, 3 lower by 1.5–5.3 mm,
// none higher), and the snapshot was made again. Then the sensitivity's derivatives came from
// the flights' tangents (LinearFlight::tangent_at) instead of landing differences: the same 40
// moved (the same feasibility, 39 the same strike to 1e-5, all 40 the same cost to 0.01 mm),
// and the snapshot was made again. Then the flight's Taylor coefficients came from two chains
// (d_{k+2} = M² d_k) and its polynomial by Estrin's scheme: every value moved in its last bits,
// so all 160 lines changed: the same feasibility for all 160, 135 the same strike to 1e-5, 149
// the same cost to 0.1 mm; 4 lower (0.4–16.5 mm) and 7 higher (0.3–31.8 mm, the two largest
// compensated default-preset plans), the accuracy of bench/planner_bench not lower
// (docs/benchmarks.md); the snapshot was made again. Then the default preset's refinement and
// the compensation read the landing's Jacobian from the flights' tangents
// (StrikeProblem::linearized) instead of central differences, and the refinement differences
// the terms forwards: the paper preset's uncompensated plans are unchanged; of all 160, the
// same feasibility, 141 the same strike to 1e-5, 149 the same cost to 0.1 mm, 3 lower
// (1.9–31.8 mm) and 8 higher (1.5–18.5 mm; 7 of the 11 are compensated plans, whose cost is the
// linear model's for a strike corrected for the world), with 6 % fewer evaluations, and the
// accuracy of bench/planner_bench and bench/world_bench not lower (docs/benchmarks.md); the
// snapshot was made again. Then a plan whose motion cannot be planned became infeasible: one
// line (request 155, compensated, with a racket state) went from feasible with no motion to
// infeasible, the same strike; the other 159 are unchanged. Then the world's integrator took
// 1e-8 a step and steps of up to 50 ms (1e-9 and 20 ms before): 23 lines changed, every one a
// compensated plan's (the compensation flies the world); the same feasibility for all 160, 21
// the same strike to 1e-5 and the same cost to 1e-7 m, 2 lower (by 1.0 and 23.4 mm), none
// higher. Then the refinement with the tangents differenced the terms along the landing's null
// space only (N − 2 directions, not N): the 20 default-preset lines with objectives changed, the
// same feasibility, 17 the same strike to 1e-5, 19 the same cost to 0.1 mm, 1 higher (by
// 0.26 mm), with 5 % fewer evaluations. Then the world's landing flew on one integration past the
// net plane (physics::land_over_net) instead of a second flight from it: 23 lines changed, every
// one a compensated plan's; the same feasibility, 22 the same strike to 1e-5 and the same cost
// to 0.1 mm, 1 higher (by 0.96 mm: a compensated strike's cost on the linear model). Then the
// linear flight's root solve judged Newton's convergence before its bracket's safeguard (a
// converged iterate no longer went on through bisections, and the time returned moved within
// the solve's 1e-10 s): 28 lines changed; the same feasibility for all 160, 153 the same strike
// to 1e-5, 156 the same cost to 0.1 mm, 4 lower (by 0.13–33.3 mm), none higher.
//
// Regenerate (only for a change meant to alter plans, with its figures in the commit message):
//   PINGPONG_WRITE_GOLDEN=tests/engine/planner/paper_golden.inc build/bin/planner_paper_golden_test
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "engine/planner/strike_planner.hpp"

namespace pingpong::planner {
namespace {

constexpr std::array<const char*, 160> kGolden = {
#include "tests/engine/planner/paper_golden.inc"
};

constexpr const char* kHeader =
    "// The paper robot's plans: one line per request of paper_golden_test.cpp, in its order\n"
    "// (feasible, T, v_xr, v_yr, v_zr, cost, landing x, evaluations, motion segments of the x\n"
    "// axis), doubles as hex floats. Generated by the test (see its header), not edited.\n";

std::string line_of(const StrikePlan& p) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%d %a %a %a %a %a %a %ld %d", p.feasible ? 1 : 0, p.strike[0],
                p.strike[1], p.strike[2], p.strike[3], p.outcome.cost, p.outcome.landing.x(),
                p.evaluations, p.motion ? p.motion->axes[0].count : 0);
  return buf;
}

TEST(PaperGolden, PlansAreTheSnapshotsBitForBit) {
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
  const char* write_to = std::getenv("PINGPONG_WRITE_GOLDEN");
  std::string written;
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
          if (write_to != nullptr) written += "    \"" + line_of(plan) + "\",\n";
          EXPECT_EQ(line_of(plan), kGolden[i]) << "request " << i;
          EXPECT_EQ(plan.strike[4], 0.0);
          EXPECT_EQ(plan.strike[5], 0.0);
          ++i;
        }
      }
    }
  }
  EXPECT_EQ(i, kGolden.size());
  if (write_to != nullptr) {
    std::FILE* out = std::fopen(write_to, "w");
    ASSERT_NE(out, nullptr) << write_to;
    std::fputs(kHeader, out);
    std::fputs(written.c_str(), out);
    std::fclose(out);
  }
}

}  // namespace
}  // namespace pingpong::planner
