// Tests of the JSON request decoders and answers (server/api/): decode_plan and decode_simulate
// on valid requests and on every kind of bad input (each a FieldError naming the exact field),
// the JSON printer (shortest round-trip doubles), and the shape of run_simulate's and run_plan's answers.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/field_error.hpp"

#include "server/api/json_util.hpp"
#include "server/api/plan_api.hpp"
#include "server/api/simulate_api.hpp"

namespace pingpong::api {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A minimal valid plan request (case 1 of the paper).
json plan_request() {
  return json::parse(R"({
    "ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0], "spin": [10, 10, 10]},
    "target": [-0.3, 1.0]
  })");
}

// A plan request with every optional field present.
json full_plan_request() {
  return json::parse(R"({
    "ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0], "spin": [10, 10, 10]},
    "target": [-0.3, 1.0],
    "objectives": [
      {"quantity": "landing_speed", "goal": "max", "weight": 0.5},
      {"quantity": "landing_vz", "goal": "min", "weight": 0.01},
      {"quantity": "spin_xy", "weight": 1}
    ],
    "planner": {"preset": "paper", "swarm": 12, "iterations": 7, "inertia": 0.5,
                "cognitive": 1.25, "social": 1.75, "seed": 18446744073709551615,
                "infeasible": "ranked", "refine_iterations": 3}
  })");
}

json simulate_request() {
  return json::parse(R"({
    "ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0]}
  })");
}

json full_simulate_request() {
  return json::parse(R"({
    "ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0], "spin": [10, 10, 10]},
    "model": "world",
    "duration": 1.5,
    "times": [0.0, 0.25, 0.1, 1.5]
  })");
}

// Runs `decode` on `request` and checks it throws a FieldError naming exactly `field`, whose
// message is "<field>: <reason>" with a non-empty reason.
using pingpong::testing::expect_field_error;

const auto kDecodePlan = [](const json& j) { (void)decode_plan(j); };
const auto kDecodeSimulate = [](const json& j) { (void)decode_simulate(j); };

// A bad variant of a request: a change to make and the field the error must name.
struct BadInput {
  std::string what;
  std::function<void(json&)> change;
  std::string field;
};

// ---------------------------------------------------------------------------------------------
// decode_plan: valid requests

TEST(DecodePlan, AbsentOptionalFieldsTakeTheirDefaults) {
  json request = plan_request();
  request["ball"].erase("spin");
  const PlanJob job = decode_plan(request);
  EXPECT_EQ(job.request.ball.position, physics::Vec3(-0.2, -0.4, 0.0));
  EXPECT_EQ(job.request.ball.velocity, physics::Vec3(0.5, -5.0, 4.0));
  EXPECT_EQ(job.request.ball.spin, physics::Vec3::Zero());
  EXPECT_EQ(job.request.target, planner::Vec2(-0.3, 1.0));
  EXPECT_TRUE(job.request.objectives.empty());
  EXPECT_EQ(job.preset, planner::Preset::kDefault);
  const planner::PlannerOptions d = planner::preset_options(planner::Preset::kDefault);
  const planner::PlannerOptions& o = job.request.options;
  EXPECT_EQ(o.swarm, d.swarm);
  EXPECT_EQ(o.iterations, d.iterations);
  EXPECT_EQ(o.inertia, d.inertia);
  EXPECT_EQ(o.cognitive, d.cognitive);
  EXPECT_EQ(o.social, d.social);
  EXPECT_EQ(o.seed, d.seed);
  EXPECT_EQ(o.infeasible, d.infeasible);
  EXPECT_EQ(o.refine_iterations, d.refine_iterations);
}

TEST(DecodePlan, EveryOptionalFieldIsRead) {
  const PlanJob job = decode_plan(full_plan_request());
  EXPECT_EQ(job.request.ball.spin, physics::Vec3(10, 10, 10));
  ASSERT_EQ(job.request.objectives.size(), 3u);
  EXPECT_EQ(job.request.objectives[0].quantity, planner::Quantity::kLandingSpeed);
  EXPECT_EQ(job.request.objectives[0].goal, planner::Goal::kMax);
  EXPECT_EQ(job.request.objectives[0].weight, 0.5);
  EXPECT_EQ(job.request.objectives[1].quantity, planner::Quantity::kLandingVz);
  EXPECT_EQ(job.request.objectives[1].goal, planner::Goal::kMin);
  EXPECT_EQ(job.request.objectives[1].weight, 0.01);
  EXPECT_EQ(job.request.objectives[2].quantity, planner::Quantity::kSpinXY);
  EXPECT_EQ(job.request.objectives[2].goal, planner::Goal::kMax);  // the default goal
  EXPECT_EQ(job.request.objectives[2].weight, 1.0);
  EXPECT_EQ(job.preset, planner::Preset::kPaper);
  const planner::PlannerOptions& o = job.request.options;
  EXPECT_EQ(o.swarm, 12);
  EXPECT_EQ(o.iterations, 7);
  EXPECT_EQ(o.inertia, 0.5);
  EXPECT_EQ(o.cognitive, 1.25);
  EXPECT_EQ(o.social, 1.75);
  EXPECT_EQ(o.seed, 18446744073709551615ULL);
  EXPECT_EQ(o.infeasible, planner::InfeasiblePolicy::kRanked);
  EXPECT_EQ(o.refine_iterations, 3);
}

TEST(DecodePlan, PresetAloneGivesThatPresetsOptions) {
  json request = plan_request();
  request["planner"] = {{"preset", "paper"}};
  const PlanJob paper = decode_plan(request);
  EXPECT_EQ(paper.preset, planner::Preset::kPaper);
  EXPECT_EQ(paper.request.options.swarm, 10);
  EXPECT_EQ(paper.request.options.iterations, 20);
  EXPECT_EQ(paper.request.options.inertia, 0.6);
  EXPECT_EQ(paper.request.options.infeasible, planner::InfeasiblePolicy::kInfinity);
  EXPECT_EQ(paper.request.options.refine_iterations, 0);
  request["planner"] = json::object();
  EXPECT_EQ(decode_plan(request).preset, planner::Preset::kDefault);
  // Integral floats are integers; boundaries are allowed.
  request["planner"] = json::parse(R"({"swarm": 3.0, "iterations": 0, "refine_iterations": 50,
                                       "seed": 0, "infeasible": "infinity"})");
  const PlanJob edge = decode_plan(request);
  EXPECT_EQ(edge.request.options.swarm, 3);
  EXPECT_EQ(edge.request.options.iterations, 0);
  EXPECT_EQ(edge.request.options.refine_iterations, 50);
  EXPECT_EQ(edge.request.options.seed, 0u);
  EXPECT_EQ(edge.request.options.infeasible, planner::InfeasiblePolicy::kInfinity);
  // Empty objectives and a zero weight are fine.
  request = plan_request();
  request["objectives"] = json::array();
  EXPECT_TRUE(decode_plan(request).request.objectives.empty());
  request["objectives"] = json::parse(R"([{"quantity": "flight_time", "weight": 0}])");
  EXPECT_EQ(decode_plan(request).request.objectives.at(0).weight, 0.0);
}

// ---------------------------------------------------------------------------------------------
// decode_plan: bad input, each naming its field

TEST(DecodePlan, BadInputNamesTheField) {
  const std::vector<BadInput> cases = {
      // Required fields.
      {"missing ball", [](json& j) { j.erase("ball"); }, "ball"},
      {"missing target", [](json& j) { j.erase("target"); }, "target"},
      {"missing ball.position", [](json& j) { j["ball"].erase("position"); }, "ball.position"},
      {"missing ball.velocity", [](json& j) { j["ball"].erase("velocity"); }, "ball.velocity"},
      {"missing quantity", [](json& j) { j["objectives"][0].erase("quantity"); },
       "objectives[0].quantity"},
      {"missing weight", [](json& j) { j["objectives"][1].erase("weight"); },
       "objectives[1].weight"},
      // Unknown fields, top level and nested.
      {"unknown top-level field", [](json& j) { j["foo"] = 1; }, "foo"},
      {"unknown ball field", [](json& j) { j["ball"]["foo"] = 1; }, "ball.foo"},
      {"unknown planner field", [](json& j) { j["planner"]["foo"] = 1; }, "planner.foo"},
      {"unknown objective field", [](json& j) { j["objectives"][0]["foo"] = 1; },
       "objectives[0].foo"},
      {"misspelt field", [](json& j) { j["objective"] = json::array(); }, "objective"},
      // A member named "": the object that holds it is named (fuzz_ws_message found it).
      {"empty member name", [](json& j) { j[""] = 1; }, "request"},
      {"empty member name in ball", [](json& j) { j["ball"][""] = 1; }, "ball"},
      // Wrong types and shapes.
      {"request not an object", [](json& j) { j = json::array({1, 2}); }, "request"},
      {"ball not an object", [](json& j) { j["ball"] = json::array({1, 2, 3}); }, "ball"},
      {"planner not an object", [](json& j) { j["planner"] = "paper"; }, "planner"},
      {"objectives not an array", [](json& j) { j["objectives"] = json::object(); },
       "objectives"},
      {"objective not an object", [](json& j) { j["objectives"][1] = 3; }, "objectives[1]"},
      {"position of 2", [](json& j) { j["ball"]["position"] = {1.0, 2.0}; }, "ball.position"},
      {"velocity of 4", [](json& j) { j["ball"]["velocity"] = {1.0, 2.0, 3.0, 4.0}; },
       "ball.velocity"},
      {"spin not an array", [](json& j) { j["ball"]["spin"] = 5; }, "ball.spin"},
      {"target of 3", [](json& j) { j["target"] = {0.0, 1.0, 0.0}; }, "target"},
      {"target of 1", [](json& j) { j["target"] = {0.5}; }, "target"},
      {"string in velocity", [](json& j) { j["ball"]["velocity"][1] = "-5"; },
       "ball.velocity[1]"},
      {"null in position", [](json& j) { j["ball"]["position"][2] = nullptr; },
       "ball.position[2]"},
      {"string in target", [](json& j) { j["target"][0] = "x"; }, "target[0]"},
      {"string weight", [](json& j) { j["objectives"][0]["weight"] = "0.5"; },
       "objectives[0].weight"},
      {"string swarm", [](json& j) { j["planner"]["swarm"] = "10"; }, "planner.swarm"},
      {"string inertia", [](json& j) { j["planner"]["inertia"] = "0.6"; }, "planner.inertia"},
      {"boolean seed", [](json& j) { j["planner"]["seed"] = true; }, "planner.seed"},
      // Non-finite numbers (JSON text cannot carry them; a built document can).
      {"infinite position", [](json& j) { j["ball"]["position"][0] = kInf; },
       "ball.position[0]"},
      {"NaN spin", [](json& j) { j["ball"]["spin"][2] = kNaN; }, "ball.spin[2]"},
      {"infinite target", [](json& j) { j["target"][1] = -kInf; }, "target[1]"},
      {"NaN weight", [](json& j) { j["objectives"][0]["weight"] = kNaN; },
       "objectives[0].weight"},
      {"infinite social", [](json& j) { j["planner"]["social"] = kInf; }, "planner.social"},
      // Sanity limits.
      {"|v| > 100", [](json& j) { j["ball"]["velocity"] = {60.0, -60.0, 60.0}; },
       "ball.velocity"},
      {"|v| overflows", [](json& j) { j["ball"]["velocity"] = {1e308, 1e308, 0.0}; },
       "ball.velocity"},
      {"|w| > 2000", [](json& j) { j["ball"]["spin"] = {1200.0, 1200.0, 1200.0}; },
       "ball.spin"},
      {"position far away", [](json& j) { j["ball"]["position"] = {25.0, 0.0, 1.0}; },
       "ball.position"},
      {"below the floor", [](json& j) { j["ball"]["position"] = {2.0, 0.0, -0.9}; },
       "ball.position"},
      {"inside the table", [](json& j) { j["ball"]["position"] = {0.0, -0.5, -0.01}; },
       "ball.position"},
      {"target far away", [](json& j) { j["target"] = {0.0, 11.0}; }, "target"},
      // Objectives.
      {"bad quantity", [](json& j) { j["objectives"][0]["quantity"] = "speed"; },
       "objectives[0].quantity"},
      {"numeric quantity", [](json& j) { j["objectives"][2]["quantity"] = 0; },
       "objectives[2].quantity"},
      {"bad goal", [](json& j) { j["objectives"][1]["goal"] = "maximum"; },
       "objectives[1].goal"},
      {"numeric goal", [](json& j) { j["objectives"][0]["goal"] = 1; }, "objectives[0].goal"},
      {"negative weight", [](json& j) { j["objectives"][0]["weight"] = -0.5; },
       "objectives[0].weight"},
      {"weight > 100", [](json& j) { j["objectives"][2]["weight"] = 101; },
       "objectives[2].weight"},
      {"17 objectives",
       [](json& j) {
         j["objectives"] = json::array();
         for (int i = 0; i < 17; ++i) {
           j["objectives"].push_back({{"quantity", "spin"}, {"weight", 0.1}});
         }
       },
       "objectives"},
      // Planner options.
      {"swarm 0", [](json& j) { j["planner"]["swarm"] = 0; }, "planner.swarm"},
      {"swarm -3", [](json& j) { j["planner"]["swarm"] = -3; }, "planner.swarm"},
      {"swarm 1.5", [](json& j) { j["planner"]["swarm"] = 1.5; }, "planner.swarm"},
      {"swarm 2^64 - 1", [](json& j) { j["planner"]["swarm"] = 18446744073709551615ULL; },
       "planner.swarm"},
      {"iterations -1", [](json& j) { j["planner"]["iterations"] = -1; }, "planner.iterations"},
      {"refine_iterations 51", [](json& j) { j["planner"]["refine_iterations"] = 51; },
       "planner.refine_iterations"},
      {"negative seed", [](json& j) { j["planner"]["seed"] = -1; }, "planner.seed"},
      {"fractional seed", [](json& j) { j["planner"]["seed"] = 1.5; }, "planner.seed"},
      {"inertia 3", [](json& j) { j["planner"]["inertia"] = 3.0; }, "planner.inertia"},
      {"negative cognitive", [](json& j) { j["planner"]["cognitive"] = -0.1; },
       "planner.cognitive"},
      {"huge swarm x iterations",
       [](json& j) {
         j["planner"]["swarm"] = 100000;
         j["planner"]["iterations"] = 1000;
       },
       "planner"},
      {"bad preset", [](json& j) { j["planner"]["preset"] = "fast"; }, "planner.preset"},
      {"numeric preset", [](json& j) { j["planner"]["preset"] = 1; }, "planner.preset"},
      {"bad infeasible policy", [](json& j) { j["planner"]["infeasible"] = "zero"; },
       "planner.infeasible"},
  };
  for (const BadInput& c : cases) {
    json request = full_plan_request();
    c.change(request);
    expect_field_error(kDecodePlan, request, c.field, c.what);
  }
}

TEST(DecodePlan, HugeButAllowedEvaluationBudgetIsAccepted) {
  json request = plan_request();
  request["planner"] = {{"swarm", 10000}, {"iterations", 999}};  // 10000 × 1000 = 10^7
  EXPECT_NO_THROW((void)decode_plan(request));
  request["planner"] = {{"swarm", 10000}, {"iterations", 1000}};  // 10000 × 1001
  expect_field_error(kDecodePlan, request, "planner", "just over the budget");
}

// BUG (server/api/json_util.cpp:140-141, ObjectReader::unsigned_integer): a non-negative integer
// held as a signed JSON integer is rejected with "must be a non-negative integer". Parsed text
// always stores 0, 1, … as unsigned, so the CLI is not affected, but a document built in code
// (json{{"seed", 5}}: a signed int, as a REST handler or a test would build it) is. Fix: accept
// is_number_integer() values with get<std::int64_t>() >= 0.
TEST(DecodePlan, SeedBuiltAsASignedIntegerIsAccepted) {
  json request = plan_request();
  request["planner"] = json::object();
  request["planner"]["seed"] = std::int64_t{5};
  ASSERT_TRUE(request["planner"]["seed"].is_number_integer());
  ASSERT_FALSE(request["planner"]["seed"].is_number_unsigned());
  try {
    EXPECT_EQ(decode_plan(request).request.options.seed, 5u);
  } catch (const FieldError& e) {
    ADD_FAILURE() << "rejected: " << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// parse_json

TEST(ParseJson, OverflowingNumbersAndSyntaxErrorsNameTheDocument) {
  const std::string overflow =
      R"({"ball": {"position": [1e999, 0, 0], "velocity": [0, 0, 0]}, "target": [0, 1]})";
  for (const auto& [text, what] : std::vector<std::pair<std::string, std::string>>{
           {overflow, "request"},
           {R"({"ball": {"position": [-1e999, 0, 0]}})", "request"},
           {R"({"ball": )", "request"},
           {"", "request"},
           {R"({"target": [NaN, 1]})", "line 3"},
           {R"({"a": 1} trailing)", "line 3"}}) {
    try {
      (void)parse_json(text, what);
      ADD_FAILURE() << "no error for " << text;
    } catch (const FieldError& e) {
      EXPECT_EQ(e.field(), what) << e.what();
      EXPECT_NE(e.reason().find("invalid JSON"), std::string::npos) << e.reason();
    }
  }
  // The default name is "request"; a good document parses.
  try {
    (void)parse_json("[1e999]");
    ADD_FAILURE() << "1e999 parsed";
  } catch (const FieldError& e) {
    EXPECT_EQ(e.field(), "request");
  }
  EXPECT_EQ(parse_json(R"({"a": [1, 2.5]})")["a"][1].get<double>(), 2.5);
}

// ---------------------------------------------------------------------------------------------
// decode_simulate

TEST(DecodeSimulate, AbsentOptionalFieldsTakeTheirDefaults) {
  const SimulateRequest r = decode_simulate(simulate_request());
  EXPECT_EQ(r.ball.position, physics::Vec3(-0.2, -0.4, 0.0));
  EXPECT_EQ(r.ball.velocity, physics::Vec3(0.5, -5.0, 4.0));
  EXPECT_EQ(r.ball.spin, physics::Vec3::Zero());
  EXPECT_EQ(r.params.model, physics::FlightModelKind::kPlanner);
  EXPECT_EQ(r.params.duration, 3.0);
  EXPECT_TRUE(r.times.empty());
}

TEST(DecodeSimulate, EveryOptionalFieldIsRead) {
  const SimulateRequest r = decode_simulate(full_simulate_request());
  EXPECT_EQ(r.ball.spin, physics::Vec3(10, 10, 10));
  EXPECT_EQ(r.params.model, physics::FlightModelKind::kWorld);
  EXPECT_EQ(r.params.duration, 1.5);
  EXPECT_EQ(r.times, (std::vector<double>{0.0, 0.25, 0.1, 1.5}));  // as given, order kept
  json planner = simulate_request();
  planner["model"] = "planner";
  planner["duration"] = 60;
  planner["times"] = json::array();
  const SimulateRequest p = decode_simulate(planner);
  EXPECT_EQ(p.params.model, physics::FlightModelKind::kPlanner);
  EXPECT_EQ(p.params.duration, 60.0);
  EXPECT_TRUE(p.times.empty());
}

TEST(DecodeSimulate, BadInputNamesTheField) {
  const std::vector<BadInput> cases = {
      {"missing ball", [](json& j) { j.erase("ball"); }, "ball"},
      {"missing position", [](json& j) { j["ball"].erase("position"); }, "ball.position"},
      {"request not an object", [](json& j) { j = 3; }, "request"},
      {"unknown top-level field", [](json& j) { j["foo"] = 1; }, "foo"},
      {"unknown ball field", [](json& j) { j["ball"]["foo"] = 1; }, "ball.foo"},
      {"target is not a simulate field", [](json& j) { j["target"] = {0, 1}; }, "target"},
      {"position of 2", [](json& j) { j["ball"]["position"] = {0.0, 0.1}; }, "ball.position"},
      {"spin of 4", [](json& j) { j["ball"]["spin"] = {0, 0, 0, 0}; }, "ball.spin"},
      {"string in velocity", [](json& j) { j["ball"]["velocity"][0] = "1"; },
       "ball.velocity[0]"},
      {"infinite velocity", [](json& j) { j["ball"]["velocity"][2] = kInf; },
       "ball.velocity[2]"},
      {"|v| > 100", [](json& j) { j["ball"]["velocity"] = {0.0, 100.5, 0.0}; },
       "ball.velocity"},
      {"|w| > 2000", [](json& j) { j["ball"]["spin"] = {0.0, 0.0, -2000.5}; }, "ball.spin"},
      {"bad model", [](json& j) { j["model"] = "exact"; }, "model"},
      {"numeric model", [](json& j) { j["model"] = 1; }, "model"},
      {"negative duration", [](json& j) { j["duration"] = -1.0; }, "duration"},
      {"zero duration", [](json& j) { j["duration"] = 0.0; }, "duration"},
      {"duration > 60", [](json& j) { j["duration"] = 60.5; }, "duration"},
      {"string duration", [](json& j) { j["duration"] = "3"; }, "duration"},
      {"NaN duration", [](json& j) { j["duration"] = kNaN; }, "duration"},
      {"times not an array", [](json& j) { j["times"] = 0.5; }, "times"},
      {"time after the duration", [](json& j) { j["times"] = {0.0, 1.0, 1.6}; }, "times[2]"},
      {"negative time", [](json& j) { j["times"] = {0.5, -0.01}; }, "times[1]"},
      {"string time", [](json& j) { j["times"] = {0.0, "0.1"}; }, "times[1]"},
      {"infinite time", [](json& j) { j["times"] = {kInf}; }, "times[0]"},
      {"time after the default duration",
       [](json& j) {
         j.erase("duration");
         j["times"] = {3.5};
       },
       "times[0]"},
      {"too many times",
       [](json& j) {
         j["times"] = json::array();
         for (std::size_t i = 0; i <= kMaxTimes; ++i) j["times"].push_back(0.0);
       },
       "times"},
      {"unknown integrator", [](json& j) { j["world"] = {{"integrator", "euler"}}; },
       "world.integrator"},
      {"an RK4 step for the adaptive integrator", [](json& j) { j["world"] = {{"step", 1e-3}}; },
       "world.step"},
      {"a tolerance for RK4",
       [](json& j) { j["world"] = {{"integrator", "rk4"}, {"tolerance", 1e-9}}; },
       "world.tolerance"},
      {"tolerance too loose", [](json& j) { j["world"] = {{"tolerance", 0.1}}; },
       "world.tolerance"},
  };
  for (const BadInput& c : cases) {
    json request = full_simulate_request();
    c.change(request);
    expect_field_error(kDecodeSimulate, request, c.field, c.what);
  }
  // The boundaries are allowed.
  json edge = full_simulate_request();
  edge["times"] = {0.0, 1.5};
  edge["ball"]["velocity"] = {0.0, -100.0, 0.0};
  edge["ball"]["spin"] = {2000.0, 0.0, 0.0};
  EXPECT_NO_THROW((void)decode_simulate(edge));
}

TEST(DecodeSimulate, TheWorldsIntegratorIsChosenWithItsKnob) {
  json adaptive = full_simulate_request();
  adaptive["world"] = {{"tolerance", 1e-11}};
  const SimulateRequest a = decode_simulate(adaptive);
  using Integrator = physics::WorldFlightParams::Integrator;
  EXPECT_EQ(a.params.world.integrator, Integrator::kAdaptive);
  EXPECT_EQ(a.params.world.tolerance, 1e-11);
  json rk4 = full_simulate_request();
  rk4["world"] = {{"integrator", "rk4"}, {"step", 2e-4}};
  const SimulateRequest r = decode_simulate(rk4);
  EXPECT_EQ(r.params.world.integrator, Integrator::kRk4);
  EXPECT_EQ(r.params.world.step, 2e-4);
  // Both fly the same ball to within the integrators' errors.
  const json x = run_simulate(a), y = run_simulate(r);
  ASSERT_EQ(x.at("states").size(), y.at("states").size());
  for (std::size_t i = 0; i < x.at("states").size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(x["states"][i]["position"][k].get<double>(),
                  y["states"][i]["position"][k].get<double>(), 1e-6);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// run_simulate's answer

void expect_vec3(const json& v, const std::string& what) {
  ASSERT_TRUE(v.is_array()) << what;
  ASSERT_EQ(v.size(), 3u) << what;
  for (const auto& x : v) EXPECT_TRUE(x.is_number()) << what;
}

TEST(RunSimulate, AnswerHasOneStatePerTimeAndEveryEvent) {
  // A ball served over the net: it bounces on the opponent's half, then falls to the floor.
  json request = json::parse(R"({
    "ball": {"position": [0.0, -0.5, 0.3], "velocity": [0.2, 3.0, 1.0], "spin": [5, 0, 0]},
    "duration": 2.0,
    "times": [0.0, 0.3, 0.05, 1.9, 2.0]
  })");
  for (const char* model : {"planner", "world"}) {
    SCOPED_TRACE(model);
    request["model"] = model;
    const json answer = run_simulate(decode_simulate(request));
    EXPECT_EQ(answer.at("model"), model);
    const json& states = answer.at("states");
    ASSERT_TRUE(states.is_array());
    ASSERT_EQ(states.size(), 5u);
    for (std::size_t i = 0; i < states.size(); ++i) {
      const json& s = states[i];
      EXPECT_EQ(s.at("time").get<double>(), request["times"][i].get<double>());
      expect_vec3(s.at("position"), "position");
      expect_vec3(s.at("velocity"), "velocity");
      expect_vec3(s.at("spin"), "spin");
      EXPECT_TRUE(s.at("in_flight").is_boolean());
      EXPECT_EQ(s.size(), 5u) << s.dump();
    }
    // The first state is the ball as given.
    EXPECT_EQ(states[0]["position"], json::parse("[0.0, -0.5, 0.3]"));
    EXPECT_EQ(states[0]["velocity"], json::parse("[0.2, 3.0, 1.0]"));
    EXPECT_TRUE(states[0]["in_flight"].get<bool>());

    const json& events = answer.at("events");
    ASSERT_TRUE(events.is_array());
    ASSERT_GE(events.size(), 2u) << events.dump();
    double last_time = 0.0;
    for (const json& e : events) {
      const std::string type = e.at("type").get<std::string>();
      EXPECT_TRUE(type == "bounce" || type == "net" || type == "floor") << type;
      EXPECT_GE(e.at("time").get<double>(), last_time);
      last_time = e.at("time").get<double>();
      expect_vec3(e.at("position"), "event position");
      expect_vec3(e.at("velocity"), "event velocity");
      expect_vec3(e.at("spin"), "event spin");
      EXPECT_TRUE(e.at("on_table").is_boolean());
      const std::string side = e.at("side").get<std::string>();
      EXPECT_TRUE(side == "robot" || side == "opponent") << side;
      EXPECT_EQ(e.size(), 7u) << e.dump();
    }
    const json& bounce = events[0];
    EXPECT_EQ(bounce["type"], "bounce");
    EXPECT_EQ(bounce["on_table"], true);
    EXPECT_EQ(bounce["side"], "opponent");
    EXPECT_EQ(bounce["position"][2].get<double>(), 0.0);
    EXPECT_GT(bounce["velocity"][2].get<double>(), 0.0);  // just after the bounce
    const json& floor = events.back();
    EXPECT_EQ(floor["type"], "floor");
    EXPECT_EQ(floor["on_table"], false);
    // After the floor the ball is no longer in flight.
    EXPECT_FALSE(states[4]["in_flight"].get<bool>());
    EXPECT_LE(answer.at("end_time").get<double>(), 2.0);
  }
}

TEST(RunSimulate, WithoutTimesSamplesEveryCentisecondToTheEnd) {
  json request = simulate_request();
  request["duration"] = 0.25;
  const json answer = run_simulate(decode_simulate(request));
  const json& states = answer.at("states");
  ASSERT_EQ(states.size(), 26u);  // 0, 0.01, …, 0.25
  for (std::size_t i = 0; i < states.size(); ++i) {
    EXPECT_NEAR(states[i]["time"].get<double>(), 0.01 * static_cast<double>(i), 1e-12);
  }
  EXPECT_EQ(answer.at("end_time").get<double>(), 0.25);
  EXPECT_TRUE(answer.at("events").is_array());
}

// ---------------------------------------------------------------------------------------------
// The printer and run_plan's answer

TEST(DumpJson, PrintsTheShortestFormThatReadsBackExactly) {
  const json j = {{"x", -0.2}, {"y", 0.1}, {"n", 3}, {"inf", kInf}, {"s", "a\"b"}, {"b", true}};
  EXPECT_EQ(dump_json(j), R"({"x":-0.2,"y":0.1,"n":3,"inf":null,"s":"a\"b","b":true})");
  EXPECT_EQ(dump_json(json::array({0.3, kNaN, 1e-300, 5e-324})), "[0.3,null,1e-300,5e-324]");
  // Round trip, bit for bit, over doubles of every magnitude (a fixed LCG: deterministic).
  const double x = 0.1 + 0.2;
  EXPECT_EQ(dump_json(json::array({x})), "[0.30000000000000004]");
  std::uint64_t state = 12345;
  for (int i = 0; i < 20000; ++i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    double d;
    const std::uint64_t bits = state & 0x7FEFFFFFFFFFFFFFULL;  // finite, either sign below
    std::memcpy(&d, &bits, sizeof d);
    if (i % 2 == 1) d = -d;
    ASSERT_EQ(json::parse(dump_json(json::array({d})))[0].get<double>(), d) << i;
  }
  // Invalid UTF-8 is replaced, not thrown.
  EXPECT_EQ(dump_json(json(std::string("a\xff"))), "\"a\xef\xbf\xbd\"");
}

TEST(RunPlan, AnswerShapeForAFeasibleAndAnInfeasiblePlan) {
  json request = full_plan_request();
  request["planner"] = json::parse(R"({"preset": "paper", "seed": 1})");
  const PlanJob job = decode_plan(request);
  const json answer = run_plan(job);
  ASSERT_EQ(answer.at("feasible"), true) << answer.dump();
  EXPECT_EQ(answer.at("target_valid"), true);
  EXPECT_FALSE(answer.contains("reason"));
  EXPECT_EQ(answer.at("strike").at("racket_velocity").size(), 3u);
  expect_vec3(answer.at("strike").at("position"), "strike position");
  EXPECT_EQ(answer.at("predicted").at("landing").size(), 2u);
  EXPECT_EQ(answer.at("objectives").size(), 3u);
  EXPECT_EQ(answer.at("objectives")[0].at("quantity"), "landing_speed");
  EXPECT_EQ(answer.at("preset"), "paper");
  EXPECT_EQ(answer.at("evaluations"), 210);
  const json& window = answer.at("search_window");
  ASSERT_EQ(window.size(), 2u);
  const double t = answer["strike"]["time"].get<double>();
  EXPECT_GE(t, window[0].get<double>());
  EXPECT_LE(t, window[1].get<double>());

  json far = plan_request();
  far["ball"] = {{"position", {0.0, -1.3, 0.0}}, {"velocity", {0.0, -7.0, 1.0}}};
  const json none = run_plan(decode_plan(far));
  EXPECT_EQ(none.at("feasible"), false);
  EXPECT_FALSE(none.at("reason").get<std::string>().empty());
  EXPECT_FALSE(none.contains("strike"));
}

}  // namespace
}  // namespace pingpong::api
