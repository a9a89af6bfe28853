// The paper's simulation results (§VI: cases 1–3 and the four rows of Table I) replayed with the
// paper's inputs and objectives (MODEL §6, last paragraph), for the paper and the default
// preset, beside the paper's printed figures; and why they differ (MODEL §7).
// Usage: paper_cases [--out FILE]     (markdown on stdout; --out also writes it to FILE)
// docs/paper-cases.md is this program's output: `build/bin/paper_cases --out docs/paper-cases.md`.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "engine/physics/linear_flight.hpp"
#include "engine/planner/strike_planner.hpp"

using namespace pingpong;
using physics::BallState;
using physics::Vec3;
using planner::Goal;
using planner::Objective;
using planner::Quantity;
using planner::StrikeVector;
using planner::Vec2;

namespace {

constexpr int kTimingRepeats = 200;  // plans timed per case and preset (same seed)
constexpr int kSeeds = 20;           // seeds the result is re-planned with
constexpr std::uint64_t kSeed = 1;   // the seed of the reported plan
constexpr std::uint64_t kFirstExtraSeed = 101;  // the 20 seeds: 101 … 120
constexpr double kTableWeight = 0.5;            // our choice for Table I (not printed)

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buffer[2048];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  return buffer;
}

struct PaperCase {
  std::string name;
  BallState ball;
  Vec2 target;
  std::vector<Objective> objectives;
  std::optional<StrikeVector> printed_strike;  // (26), (29), (32)
  std::string printed_result;                  // the paper's claims, in its words and figures
  std::string objective_text;                  // the paper's "other objective"
};

BallState ball(Vec3 p, Vec3 v, Vec3 w) {
  BallState b;
  b.position = p;
  b.velocity = v;
  b.spin = w;
  return b;
}

std::vector<PaperCase> paper_cases() {
  // Table I prints neither the incoming ball nor the weights: case 1's ball, weight 0.5.
  const BallState case1 = ball({-0.2, -0.4, 0.0}, {0.5, -5.0, 4.0}, {10.0, 10.0, 10.0});
  std::vector<PaperCase> cases;
  cases.push_back({"Case 1", case1, {-0.3, 1.0}, {{Quantity::kLandingSpeed, Goal::kMax, 0.5}},
                   planner::make_strike(0.82, -0.25, 0.91, 1.14),
                   "p* = (0.82, -0.25, 0.91, 1.14) (26); lands \"exactly\" at (-0.3, 1) with "
                   "|v| = 6.6 m/s",
                   "increase the landing speed (25)"});
  cases.push_back({"Case 2", ball({0.5, -0.1, 0.0}, {0.7, -2.0, 3.0}, {-6.0, 5.0, 0.0}),
                   {0.75, 0.3}, {{Quantity::kSpinXY, Goal::kMax, 1.0}},
                   planner::make_strike(1.35, -2.5, 1.09, 0.03),
                   "p* = (1.35, -2.5, 1.09, 0.03) (29); no landing or spin printed",
                   "increase the spin about x and y (28)"});
  cases.push_back({"Case 3", ball({0.0, -1.0, 0.0}, {0.0, -5.0, 3.0}, {1.0, 5.0, -5.0}),
                   {-0.2, 1.0},
                   {{Quantity::kLandingVz, Goal::kMin, 0.01}, {Quantity::kLandingVy, Goal::kMax, 0.5}},
                   planner::make_strike(0.51, -1.61, 1.02, 3.43),
                   "p* = (0.51, -1.61, 1.02, 3.43) (32); no landing or velocities printed",
                   "increase |v_y|, lower |v_z| at the landing (31)"});
  cases.push_back({"Table I row 1", case1, {0.0, 0.5},
                   {{Quantity::kMaxHeight, Goal::kMax, kTableWeight}}, std::nullopt,
                   "reached (-0.01, 0.50); maximum height 1.07 m; 0.089 s",
                   "increase the maximum height"});
  cases.push_back({"Table I row 2", case1, {-0.7, 0.3},
                   {{Quantity::kSpinX, Goal::kMax, kTableWeight}}, std::nullopt,
                   "reached (-0.66, 0.33); spin about x 16 rad/s; 0.087 s",
                   "increase the spin about x"});
  cases.push_back({"Table I row 3", case1, {0.3, 1.37},
                   {{Quantity::kMaxHeight, Goal::kMin, kTableWeight}}, std::nullopt,
                   "reached (0.3, 1.37); maximum height after rebound 18 cm; 0.072 s",
                   "decrease the maximum height"});
  cases.push_back({"Table I row 4", case1, {0.0, 0.0}, {}, std::nullopt,
                   "reached (0, 0.12), \"the closest reachable feasible target\"; 0.063 s",
                   "none (invalid target, on the net)"});
  return cases;
}

std::string vec3(const Vec3& v, int digits = 2) {
  return format("(%.*f, %.*f, %.*f)", digits, v.x(), digits, v.y(), digits, v.z());
}
std::string vec2(const Vec2& v, int digits = 3) {
  return format("(%.*f, %.*f)", digits, v.x(), digits, v.y());
}
std::string strike(const StrikeVector& p) {
  return format("(%.3f; %.2f, %.2f, %.2f)", p[0], p[1], p[2], p[3]);
}
std::string objective_spec(const std::vector<Objective>& objectives) {
  if (objectives.empty()) return "none";
  std::string s;
  for (const auto& o : objectives) {
    if (!s.empty()) s += ", ";
    s += format("{%s, %s, %g}", std::string(planner::to_string(o.quantity)).c_str(),
                o.goal == Goal::kMax ? "max" : "min", o.weight);
  }
  return s;
}
const char* unit(Quantity q) {
  switch (q) {
    case Quantity::kLandingSpeed:
    case Quantity::kLandingVy:
    case Quantity::kLandingVz:
      return "m/s";
    case Quantity::kSpin:
    case Quantity::kSpinX:
    case Quantity::kSpinY:
    case Quantity::kSpinZ:
    case Quantity::kSpinXY:
      return "rad/s";
    case Quantity::kMaxHeight:
    case Quantity::kNetClearance:
    case Quantity::kSensitivity:
      return "m";
    case Quantity::kFlightTime:
      return "s";
  }
  return "";
}
// The objectives' values for a feasible outcome, plus the landing speed (case 1's figure).
std::string objective_values(const std::vector<Objective>& objectives,
                             const planner::StrikeOutcome& o) {
  if (!o.feasible()) return "-";
  std::string s;
  for (const auto& obj : objectives) {
    if (!s.empty()) s += "; ";
    s += format("%s %.3g %s", std::string(planner::to_string(obj.quantity)).c_str(),
                planner::quantity_value(obj.quantity, o), unit(obj.quantity));
  }
  const bool has_speed = std::any_of(objectives.begin(), objectives.end(), [](const Objective& x) {
    return x.quantity == Quantity::kLandingSpeed;
  });
  if (!has_speed) {
    if (!s.empty()) s += "; ";
    s += format("(landing speed %.2f m/s)", o.landing_velocity.norm());
  }
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string duration(double us) {
  if (us >= 1000.0) return format("%.2f ms", us / 1000.0);
  return format("%.0f us", us);
}

// A preset's settings, as plan_strike will use them.
std::string describe(const planner::PlannerOptions& o) {
  std::string s = format("swarm %d, %d iterations, w = %.4g, C1 = %.4g, C2 = %.4g, infeasible "
                         "strikes %s",
                         o.swarm, o.iterations, o.inertia, o.cognitive, o.social,
                         o.infeasible == planner::InfeasiblePolicy::kInfinity ? "cost +inf"
                                                                              : "ranked");
  if (o.refine_iterations > 0) {
    s += format(", Gauss-Newton refinement (%d iterations from %d start%s)", o.refine_iterations,
                o.refine_starts, o.refine_starts == 1 ? "" : "s");
  }
  if (o.max_restarts > 0) {
    s += format(", up to %d restarts while the landing misses a valid target by more than %.1f "
                "mm",
                o.max_restarts, 1000.0 * o.restart_tolerance);
  }
  if (o.require_legal_landing) s += ", landings off the opponent's half infeasible";
  return s;
}

struct Replay {
  planner::StrikePlan plan;
  double median_us = 0.0;
  int seeds_feasible = 0;
  double worst_error = 0.0;  // over the feasible re-plans [m]
  std::vector<planner::StrikeOutcome> seed_outcomes;  // the feasible re-plans
};

// `with_objectives` false: the same request for the target alone.
Replay replay(const planner::StrikeModel& model, const PaperCase& c, planner::Preset preset,
              bool with_objectives = true) {
  planner::PlanRequest req;
  req.ball = c.ball;
  req.target = c.target;
  if (with_objectives) req.objectives = c.objectives;
  req.options = planner::preset_options(preset);
  req.options.seed = kSeed;
  Replay r;
  r.plan = planner::plan_strike(model, req);
  std::vector<double> us;
  us.reserve(kTimingRepeats);
  for (int i = 0; i < kTimingRepeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const planner::StrikePlan again = planner::plan_strike(model, req);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (again.strike != r.plan.strike) {
      std::fprintf(stderr, "paper_cases: %s: the same seed gave a different strike\n",
                   c.name.c_str());
    }
  }
  r.median_us = median(us);
  for (int k = 0; k < kSeeds; ++k) {
    req.options.seed = kFirstExtraSeed + static_cast<std::uint64_t>(k);
    const planner::StrikePlan p = planner::plan_strike(model, req);
    if (!p.feasible) continue;
    ++r.seeds_feasible;
    r.worst_error = std::max(r.worst_error, p.outcome.error);
    r.seed_outcomes.push_back(p.outcome);
  }
  return r;
}

// A far longer search of the same cost (the default preset's rules, 100x200, GN8 from 8 starts,
// no restarts, best of 3 seeds): what the cost's minimum looks like, to tell the optimiser's shortfall from
// the physics (an unreachable target) and from the objective terms' pull off the target.
// `with_objectives` false: the target alone (the closest landing this ball allows).
planner::StrikePlan reference(const planner::StrikeModel& model, const PaperCase& c,
                              bool with_objectives = true) {
  planner::PlanRequest req;
  req.ball = c.ball;
  req.target = c.target;
  if (with_objectives) req.objectives = c.objectives;
  req.options = planner::preset_options(planner::Preset::kDefault);
  req.options.swarm = 100;
  req.options.iterations = 200;
  req.options.refine_iterations = 8;
  req.options.refine_starts = 8;
  req.options.max_restarts = 0;
  planner::StrikePlan best;
  for (std::uint64_t seed = 7; seed < 10; ++seed) {
    req.options.seed = seed;
    planner::StrikePlan p = planner::plan_strike(model, req);
    if (p.feasible && (!best.feasible || p.outcome.cost < best.outcome.cost)) best = p;
    if (!best.feasible && seed == 7) best = p;
  }
  return best;
}

std::string replay_row(const PaperCase& c, const char* preset, const Replay& r) {
  const planner::StrikePlan& p = r.plan;
  const planner::StrikeOutcome& o = p.outcome;
  const std::string landing = o.feasible() ? vec2(o.landing) : "-";
  const std::string error = o.feasible() ? format("%.3f", 100.0 * o.error) : "-";
  const std::string seeds =
      r.seeds_feasible ? format("%.3f cm (%d/%d feasible)", 100.0 * r.worst_error,
                                r.seeds_feasible, kSeeds)
                       : format("none feasible (0/%d)", kSeeds);
  const std::string cost = o.feasible() ? format("%.4f", o.cost) : "-";
  return format("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %ld | %s | %s |\n", c.name.c_str(),
                preset, strike(p.strike).c_str(), landing.c_str(), error.c_str(), cost.c_str(),
                objective_values(c.objectives, o).c_str(),
                p.feasible ? "yes" : ("no: " + p.reason).c_str(), p.target_valid ? "yes" : "no",
                p.evaluations, duration(r.median_us).c_str(), seeds.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const char* out_path = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc) {
      out_path = argv[++i];
    } else {
      std::fprintf(stderr, "usage: paper_cases [--out FILE]\n");
      return 2;
    }
  }
  const planner::StrikeModel model;
  const auto cases = paper_cases();
  std::string md;

  md += "# The paper's cases 1-3 and Table I, replayed\n\n";
  md += "> Generated by `build/bin/paper_cases --out docs/paper-cases.md` "
        "(bench/paper_cases.cpp). Do not edit this file by hand: change the program and run it "
        "again. Times are measured on the machine that ran it.\n\n";
  md += format(
      "Every case is planned with the paper's incoming ball, target and objective terms (MODEL "
      "§6) on the planner's model with MODEL's defaults (`StrikeModel{}`), seed %llu, once with "
      "each preset:\n\n- `paper`: %s;\n- `default`: %s.\n\n*Time/plan* is the median of %d "
      "plans of the same request and seed (steady_clock, one thread). *Worst error of %d seeds* "
      "re-plans the same request with seeds %llu-%llu and gives the largest landing error among "
      "the feasible plans, to show that the reported plan is not a lucky seed.\n\n",
      static_cast<unsigned long long>(kSeed),
      describe(planner::preset_options(planner::Preset::kPaper)).c_str(),
      describe(planner::preset_options(planner::Preset::kDefault)).c_str(), kTimingRepeats,
      kSeeds, static_cast<unsigned long long>(kFirstExtraSeed),
      static_cast<unsigned long long>(kFirstExtraSeed + kSeeds - 1));
  md += format(
      "**Our choices for Table I.** The paper prints neither the incoming ball nor the weights "
      "of Table I's rows. We use case 1's ball for all four rows and weight %g for every "
      "objective term.\n\n",
      kTableWeight);

  md += "## Inputs\n\n";
  md += "| case | ball at t = 0: position m; velocity m/s; spin rad/s | target (x, y) m | "
        "objective terms (ours) | the paper's objective |\n|---|---|---|---|---|\n";
  for (const auto& c : cases) {
    md += format("| %s | %s; %s; %s | %s | %s | %s |\n", c.name.c_str(),
                 vec3(c.ball.position, 1).c_str(), vec3(c.ball.velocity, 1).c_str(),
                 vec3(c.ball.spin, 0).c_str(), vec2(c.target, 2).c_str(),
                 objective_spec(c.objectives).c_str(), c.objective_text.c_str());
  }

  md += "\n## Results\n\n";
  md += format("| case | preset | strike (T s; v_xr, v_yr, v_zr m/s) | landing (x, y) m | error cm "
               "| cost | objective value(s) | feasible | target valid | evaluations | time/plan | "
               "worst error of %d seeds |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
               kSeeds);
  std::vector<Replay> paper_runs, default_runs;
  for (const auto& c : cases) {
    paper_runs.push_back(replay(model, c, planner::Preset::kPaper));
    default_runs.push_back(replay(model, c, planner::Preset::kDefault));
    md += replay_row(c, "paper", paper_runs.back());
    md += replay_row(c, "default", default_runs.back());
  }

  md += "\n*Cost* is MODEL §6's: the landing error in metres plus the objective terms, so a "
        "plan may land off the target on purpose when the terms pay for it (the weights are the "
        "paper's, or ours for Table I).\n";

  md += "\n## Beside the paper's printed figures\n\n";
  md += "The last column is a far longer search of the same cost (the default preset's rules "
        "with swarm 100, 200 iterations, Gauss-Newton from 8 starts, no restarts; best of seeds 7-9): close "
        "to the best this cost allows, it tells an unreachable target or the objective terms' "
        "pull apart from a shortfall of the presets.\n\n";
  md += "| case | the paper prints | ours, paper preset | ours, default preset | long search |\n"
        "|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto summary = [&](const Replay& r) {
      const auto& o = r.plan.outcome;
      if (!o.feasible()) return format("infeasible (%s)", r.plan.reason.c_str());
      return format("landing %s, error %.2f cm, cost %.4f; %s; %s", vec2(o.landing, 2).c_str(),
                    100.0 * o.error, o.cost, objective_values(cases[i].objectives, o).c_str(),
                    duration(r.median_us).c_str());
    };
    const planner::StrikePlan ref = reference(model, cases[i]);
    const std::string ref_text =
        ref.feasible ? format("landing %s, error %.2f cm, cost %.4f; %s",
                              vec2(ref.outcome.landing, 2).c_str(), 100.0 * ref.outcome.error,
                              ref.outcome.cost,
                              objective_values(cases[i].objectives, ref.outcome).c_str())
                     : format("infeasible (%s)", ref.reason.c_str());
    md += format("| %s | %s | %s | %s | %s |\n", cases[i].name.c_str(),
                 cases[i].printed_result.c_str(), summary(paper_runs[i]).c_str(),
                 summary(default_runs[i]).c_str(), ref_text.c_str());
  }

  md += "\n## The cases' claims\n\n";
  md += format(
      "The paper claims that a strike exists, that the target is reached and that the extra "
      "objective is served. Per row, for the default preset: whether the plan is feasible and "
      "its landing error; the closest landing this ball allows at all (the long search on the "
      "target alone, no objective terms), which separates an unreachable target from a "
      "shortfall of the planner; and each objective's median value over the %d seeds with its "
      "term against the same preset and seeds planning for the target alone, which shows "
      "whether the term moves the strike the way it asks.\n\n",
      kSeeds);
  md += format("| case | feasible | error cm (default) | closest reachable landing: error cm | "
               "objective, median of %d seeds: with its term / target alone |\n"
               "|---|---|---|---|---|\n",
               kSeeds);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const PaperCase& c = cases[i];
    const Replay& with = default_runs[i];
    const planner::StrikePlan closest = reference(model, c, false);
    std::string served;
    if (!c.objectives.empty()) {
      const Replay alone = replay(model, c, planner::Preset::kDefault, false);
      for (const auto& obj : c.objectives) {
        if (with.seed_outcomes.empty() || alone.seed_outcomes.empty()) break;
        const auto med = [&](const std::vector<planner::StrikeOutcome>& v) {
          std::vector<double> q;
          for (const auto& o : v) q.push_back(planner::quantity_value(obj.quantity, o));
          return median(q);
        };
        const double a = med(with.seed_outcomes), b = med(alone.seed_outcomes);
        const bool better = obj.goal == Goal::kMax ? a > b : a < b;
        if (!served.empty()) served += "; ";
        served += format("%s (%s): %.3g / %.3g %s, %s",
                         std::string(planner::to_string(obj.quantity)).c_str(),
                         obj.goal == Goal::kMax ? "max" : "min", a, b, unit(obj.quantity),
                         better ? "served" : "not served");
      }
    }
    if (served.empty()) served.push_back('-');  // (operator=("-") trips GCC 12's -Wrestrict)
    const planner::StrikePlan& plan = with.plan;
    const std::string error = plan.feasible ? format("%.3f", 100.0 * plan.outcome.error) : "-";
    const std::string reach = closest.feasible
                                  ? format("%.3f", 100.0 * closest.outcome.error)
                                  : format("none: %s", closest.reason.c_str());
    md += format("| %s | %s | %s | %s | %s |\n", c.name.c_str(), plan.feasible ? "yes" : "no",
                 error.c_str(), reach.c_str(), served.c_str());
  }

  md += "\n## Why they differ\n\n";
  md += "**The printed strikes are not reachable under the printed model** (MODEL §7). A strike "
        "must meet the ball inside the robot's workspace (MODEL §6 rule 1: x in [-1.0125, "
        "1.0125], y in [-1.62, 0], z in [0.05, 0.76] m) before it meets the table again; the "
        "planner searches T over exactly the times the ball is there (the window below). Each "
        "printed strike, evaluated as printed with `StrikeProblem::evaluate` on the paper's "
        "ball, target and objectives:\n\n";
  md += "| case | printed strike (T s; v_r m/s) | T window of that ball s | ball at the printed "
        "T (x, y, z) m | outside the workspace by | evaluate() says |\n|---|---|---|---|---|---|\n";
  for (const auto& c : cases) {
    if (!c.printed_strike) continue;
    const bool valid = planner::target_is_valid(model.table, c.target);
    const planner::StrikeProblem problem(model, c.ball, c.target, c.objectives, !valid,
                                         planner::InfeasiblePolicy::kInfinity);
    const planner::StrikeOutcome o = problem.evaluate(*c.printed_strike);
    const physics::LinearFlight flight(model.flight, c.ball);
    const Vec3 at = flight.position_at((*c.printed_strike)[0]);
    const std::string verdict =
        o.feasible() ? format("feasible, landing %s, error %.2f cm", vec2(o.landing).c_str(),
                              100.0 * o.error)
                     : format("infeasible: %s (violation %.3f)",
                              std::string(planner::to_string(o.infeasibility)).c_str(),
                              o.violation);
    md += format("| %s | %s | [%.3f, %.3f] | %s | %.2f m | %s |\n", c.name.c_str(),
                 strike(*c.printed_strike).c_str(), problem.window_begin(), problem.window_end(),
                 vec3(at).c_str(), model.robot.workspace.distance(at), verdict.c_str());
  }
  {
    const PaperCase& c1 = cases[0];
    const double T = (*c1.printed_strike)[0];
    const physics::LinearFlight flight(model.flight, c1.ball);
    Vec3 at, v;
    flight.kinematics_at(T, &at, &v);
    const double end = -model.table.half_length();
    md += format(
        "\nCase 1 in detail: on the planner's flight model (`LinearFlight`, Kv = %.2f, km = "
        "%.3f) the ball leaves (-0.2, -0.4, 0) at (0.5, -5, 4) m/s; at the printed T = %.2f s "
        "it is at %s m moving at %s m/s: %.2f m beyond the robot's end of the table (y = "
        "%.2f), %.2f m outside the workspace%s. The ball is inside the workspace only for T in "
        "[%.3f, %.3f] s.\n\n",
        model.flight.kv, model.flight.km, T, vec3(at).c_str(), vec3(v).c_str(), end - at.y(),
        end, model.robot.workspace.distance(at), at.z() < 0.0 ? ", and below the table's surface" : "",
        planner::StrikeProblem(model, c1.ball, c1.target, c1.objectives, false,
                               planner::InfeasiblePolicy::kInfinity)
            .window_begin(),
        planner::StrikeProblem(model, c1.ball, c1.target, c1.objectives, false,
                               planner::InfeasiblePolicy::kInfinity)
            .window_end());
  }
  md += "So the replays can reproduce the cases' *claims* (see the section above), not the "
        "printed numbers: our strikes differ from (26), (29) and (32), and the objective values "
        "differ from case 1's 6.6 m/s and Table I's accomplishments because they belong to "
        "different strikes, and for Table I to a ball (case 1's) and weights that we chose. Where "
        "the closest reachable landing is itself centimetres from the target, the target cannot "
        "be reached with that ball under MODEL's rules (the racket is always normal to y, so the "
        "ball's sideways velocity changes only through friction), whatever the optimiser.\n\n";
  md += "Other differences, all by design:\n\n";
  md += "- **Contact model.** MODEL §4 corrects the paper's printed rebound equations (eq. 10's "
        "sign, eq. 16's v_iz, the 3/(2r) factor of eqs. 19-20) and caps the tangential impulse "
        "so that the ball leaves rolling; the paper's figures were produced with its own "
        "equations.\n";
  md += "- **Presets.** The paper preset is the published algorithm (+inf for an infeasible "
        "strike). The default preset (settings above) differs on purpose: ranked infeasible "
        "costs pull the swarm towards feasibility, the refinement polishes the landing, and "
        "restarts (where it has them) re-run the search when the landing misses the target; "
        "where the objective terms or an unreachable target keep the best landing off the "
        "target, every restart is spent, which is why its time/plan is several times higher "
        "on those rows.\n";
  md += "- **Times.** The paper's 0.063-0.089 s a plan are MATLAB on the authors' machine; ours are "
        "compiled C++ on this machine, so only their order of magnitude relative to the robot's "
        "reaction time matters.\n";
  md += "- **Table I row 4.** A target on the net is invalid; the planner then minimises the "
        "distance to it over legal landings (on the opponent's half) and reports "
        "`target_valid = no`. The paper's (0, 0.12) is the closest legal landing it found; ours "
        "is the one in the table above.\n";

  std::fwrite(md.data(), 1, md.size(), stdout);
  if (out_path) {
    std::FILE* f = std::fopen(out_path, "w");
    if (!f) {
      std::fprintf(stderr, "paper_cases: cannot write %s\n", out_path);
      return 1;
    }
    std::fwrite(md.data(), 1, md.size(), f);
    std::fclose(f);
  }
  return 0;
}
