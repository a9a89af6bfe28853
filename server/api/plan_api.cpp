#include "server/api/plan_api.hpp"

#include <chrono>
#include <cmath>

namespace pingpong::api {

using planner::Goal;
using planner::Objective;
using planner::Quantity;

namespace {

// |ψ|, |θ| of the racket's current state: a sanity bound (the robot's own limits are rule 5's,
// reported as a robot_limit like the position's).
constexpr double kMaxRacketAngle = 1.5707963267948966;  // π/2 [rad]

std::string quantity_list() {
  std::string s;
  for (int i = 0; i <= static_cast<int>(planner::kLastQuantity); ++i) {
    s += (s.empty() ? "" : ", ") + std::string(planner::to_string(static_cast<Quantity>(i)));
  }
  return s;
}

}  // namespace

Objective decode_objective(const json& value, const std::string& field) {
  ObjectReader r(value, field);
  Objective o;
  const json& q = r.require("quantity");
  if (!q.is_string() || !planner::parse_quantity(q.get<std::string>(), &o.quantity)) {
    throw FieldError(field + ".quantity", "must be one of " + quantity_list());
  }
  o.goal = r.string("goal", "max", kObjectiveGoals) == "min" ? Goal::kMin : Goal::kMax;
  o.weight = r.required_number("weight", 0.0, kMaxObjectiveWeight);
  r.finish();
  return o;
}

json encode_objectives(const std::vector<Objective>& objectives) {
  json out = json::array();
  for (const auto& o : objectives) {
    out.push_back({{"quantity", std::string(planner::to_string(o.quantity))},
                   {"goal", o.goal == Goal::kMax ? "max" : "min"},
                   {"weight", o.weight}});
  }
  return out;
}

namespace {

void decode_planner(const json& value, PlanJob* job) {
  ObjectReader r(value, "planner");
  const std::string preset = r.string("preset", "default", kPresets);
  planner::parse_preset(preset, &job->preset);
  planner::PlannerOptions o = planner::preset_options(job->preset);
  o.swarm = static_cast<int>(r.integer("swarm", o.swarm, 1, 100000));
  o.iterations = static_cast<int>(r.integer("iterations", o.iterations, 0, 1000000));
  o.inertia = r.number("inertia", o.inertia, -2.0, 2.0);
  o.cognitive = r.number("cognitive", o.cognitive, 0.0, 10.0);
  o.social = r.number("social", o.social, 0.0, 10.0);
  o.seed = r.unsigned_integer("seed", o.seed);
  o.robustness = r.number("robustness", o.robustness, 0.0, 100.0);
  const std::string infeasible =
      r.string("infeasible", o.infeasible == planner::InfeasiblePolicy::kRanked ? "ranked"
                                                                              : "infinity",
               {"infinity", "ranked"});
  o.infeasible = infeasible == "ranked" ? planner::InfeasiblePolicy::kRanked
                                        : planner::InfeasiblePolicy::kInfinity;
  o.refine_iterations =
      static_cast<int>(r.integer("refine_iterations", o.refine_iterations, 0, 50));
  r.finish();
  const long evals = static_cast<long>(o.swarm) * (static_cast<long>(o.iterations) + 1);
  if (evals > kMaxPlannerEvaluations) {
    throw FieldError("planner", "swarm × (iterations + 1) must be at most 10000000, got " +
                                    std::to_string(evals));
  }
  job->request.options = o;
}

}  // namespace

PlanJob decode_plan(const json& request) {
  ObjectReader r(request, "request");
  PlanJob job;
  job.request.ball = decode_ball(r.require("ball"), "ball");
  job.request.target = as_vector<2>(r.require("target"), "target");
  if (job.request.target.cwiseAbs().maxCoeff() > 10.0) {
    throw FieldError("target", "must be within 10 m of the table's centre");
  }
  if (const json* objectives = r.get("objectives")) {
    if (!objectives->is_array()) throw FieldError("objectives", "must be an array");
    if (objectives->size() > planner::kMaxObjectives) {
      throw FieldError("objectives", "at most " + std::to_string(planner::kMaxObjectives) +
                                         " terms");
    }
    for (std::size_t i = 0; i < objectives->size(); ++i) {
      job.request.objectives.push_back(
          decode_objective((*objectives)[i], "objectives[" + std::to_string(i) + "]"));
    }
  }
  job.request.options = planner::preset_options(job.preset);
  if (const json* p = r.get("planner")) decode_planner(*p, &job);
  job.request.options.compensate = r.boolean("compensate", false);
  job.request.options.serve = r.boolean("serve", false);
  if (const json* robot = r.get("robot")) job.robot = decode_robot(*robot, "robot");
  if (const json* racket = r.get("racket")) {
    ObjectReader rr(*racket, "racket");
    planner::RobotStart start;
    start.racket.position = rr.vec3("position", std::nullopt);
    start.racket.velocity = rr.vec3("velocity", physics::Vec3::Zero());
    start.lead_time = rr.number("lead_time", 0.0, 0.0, 10.0);
    if (const json* angles = rr.get("angles")) {
      start.racket.angles = as_vector<2>(*angles, "racket.angles");
      for (int i = 0; i < 2; ++i) {
        if (std::abs(start.racket.angles[i]) > kMaxRacketAngle) {
          throw FieldError("racket.angles[" + std::to_string(i) + "]",
                           "must be within [-1.5708, 1.5708] (±90°)");
        }
      }
      if (!job.robot.model.has_wrist && start.racket.angles != robot::Vec2::Zero()) {
        throw FieldError("racket.angles", "must be [0, 0]: the robot \"" + job.robot.name +
                                              "\" has no wrist");
      }
    }
    rr.finish();
    if (start.racket.position.cwiseAbs().maxCoeff() > 20.0) {
      throw FieldError("racket.position", "must be within 20 m of the table");
    }
    if (start.racket.velocity.norm() > 100.0) {
      throw FieldError("racket.velocity", "speed must be at most 100 m/s");
    }
    job.request.robot = start;
  }
  r.finish();
  return job;
}

json encode_plan(const PlanJob& job, const planner::StrikePlan& plan, double elapsed_us) {
  json out;
  out["feasible"] = plan.feasible;
  out["target_valid"] = plan.target_valid;
  if (!plan.feasible) out["reason"] = plan.reason;
  const auto& o = plan.outcome;
  if (plan.feasible) {
    const robot::Vec2 angles = planner::strike_angles(plan.strike);
    out["strike"] = {{"time", plan.strike[0]},
                     {"racket_velocity", json::array({plan.strike[1], plan.strike[2],
                                                      plan.strike[3]})},
                     {"racket_angles", json::array({angles[0], angles[1]})},
                     {"racket_normal", encode_vec(robot::racket_normal(angles))},
                     {"position", encode_vec(o.before.position)}};
    // The planner's linear model's prediction. With compensation the strike is corrected for
    // the world, and the linear model may then judge it infeasible ("model_feasible": false).
    out["predicted"] = {{"model_feasible", o.feasible()},
                        {"landing", json::array({o.landing.x(), o.landing.y()})},
                        {"landing_velocity", encode_vec(o.landing_velocity)},
                        {"spin_after", encode_vec(o.after.spin)},
                        {"max_height", o.max_height},
                        {"net_clearance", o.net_clearance},
                        {"flight_time", o.flight_time}};
    out["error"] = o.error;
    out["cost"] = o.cost;
    json terms = encode_objectives(job.request.objectives);
    for (std::size_t i = 0; i < terms.size(); ++i) {
      terms[i]["value"] = planner::quantity_value(job.request.objectives[i].quantity, o);
    }
    out["objectives"] = std::move(terms);
  }
  if (plan.compensation) {
    const auto& c = *plan.compensation;
    const auto& w = c.world;
    if (w.lands) out["strike"]["position"] = encode_vec(w.before.position);
    out["predicted_world"] = {{"lands", w.lands},
                              {"hits_net", w.hits_net},
                              {"landing", json::array({w.landing.x(), w.landing.y()})},
                              {"landing_velocity", encode_vec(w.landing_velocity)},
                              {"flight_time", w.flight_time},
                              {"error", w.error},
                              {"strike_position", encode_vec(w.before.position)},
                              {"uncorrected_error", c.uncorrected.error},
                              {"iterations", c.iterations},
                              {"world_evaluations", c.world_evaluations}};
  }
  if (plan.motion) {
    const auto samples = robot::sample_motion(*plan.motion);
    json times = json::array(), pos = json::array(), vel = json::array(), acc = json::array();
    json angles = json::array(), rates = json::array();
    for (std::size_t i = 0; i < samples.times.size(); ++i) {
      times.push_back(samples.times[i]);
      pos.push_back(encode_vec(samples.position[i]));
      vel.push_back(encode_vec(samples.velocity[i]));
      acc.push_back(encode_vec(samples.acceleration[i]));
      angles.push_back(json::array({samples.angles[i][0], samples.angles[i][1]}));
      rates.push_back(
          json::array({samples.angular_velocity[i][0], samples.angular_velocity[i][1]}));
    }
    out["motion"] = {{"strike_time", plan.motion->strike_time},
                     {"stop_time", plan.motion->stop_time},
                     {"ready_time", plan.motion->ready_time},
                     {"times", std::move(times)},
                     {"position", std::move(pos)},
                     {"velocity", std::move(vel)},
                     {"acceleration", std::move(acc)},
                     {"angles", std::move(angles)},
                     {"angular_velocity", std::move(rates)}};
  }
  if (!plan.feasible && o.infeasibility == planner::Infeasibility::kRobotLimit) {
    const json axis =
        o.robot.axis >= 0 ? json(std::string(robot::axis_name(o.robot.axis))) : json(nullptr);
    out["robot_limit"] = {{"axis", axis},
                          {"limit", robot::to_string(o.robot.limit)},
                          {"violation", o.robot.violation}};
  }
  out["search_window"] = json::array({plan.window_begin, plan.window_end});
  out["preset"] = job.preset == planner::Preset::kPaper ? "paper" : "default";
  out["robot"] = job.robot.name;
  out["evaluations"] = plan.evaluations;
  out["elapsed_us"] = elapsed_us;
  return out;
}

json run_plan(const PlanJob& job, const planner::StrikeModel& model) {
  const planner::StrikeModel robot_model = planner::with_robot(model, job.robot.model);
  const auto start = std::chrono::steady_clock::now();
  const planner::StrikePlan plan = planner::plan_strike(robot_model, job.request);
  const auto stop = std::chrono::steady_clock::now();
  const double us = std::chrono::duration<double, std::micro>(stop - start).count();
  return encode_plan(job, plan, us);
}

}  // namespace pingpong::api
