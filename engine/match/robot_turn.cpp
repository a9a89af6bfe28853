#include "engine/match/robot_turn.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/perception/ball_filter.hpp"
#include "engine/physics/world_flight.hpp"
#include "engine/planner/compensation.hpp"

namespace pingpong::match {

const char* to_string(Sensing sensing) {
  return sensing == Sensing::kCamera ? "camera" : "state";
}

bool parse_sensing(std::string_view name, Sensing* out) {
  if (name == "camera") *out = Sensing::kCamera;
  else if (name == "state") *out = Sensing::kState;
  else return false;
  return true;
}

std::string validate(const SensingConfig& s) {
  const auto& c = s.camera;
  if (!std::isfinite(c.rate) || !(c.rate > 0.0) || c.rate > kMaxCameraRate) {
    return "camera.hz: must be a frame rate > 0 and at most 1000 Hz";
  }
  if (!std::isfinite(c.sigma) || !(c.sigma >= 0.0) || c.sigma > kMaxCameraSigma) {
    return "camera.sigma: must be ≥ 0 and at most 0.05 m (the position error per axis)";
  }
  if (!std::isfinite(c.latency) || !(c.latency >= 0.0) || c.latency > kMaxCameraLatency) {
    return "camera.latency: must be ≥ 0 and at most 0.2 s (a frame later than that arrives after "
           "the ball's shortest flight to the robot)";
  }
  if (!std::isfinite(s.commit_time) || !(s.commit_time >= 0.0) || s.commit_time > 0.2) {
    return "commit_time: must be ≥ 0 and at most 0.2 s";
  }
  const auto& n = s.state;
  for (const double v : {n.position, n.velocity, n.spin}) {
    if (!std::isfinite(v) || !(v >= 0.0)) return "state: noise deviations must be finite and ≥ 0";
  }
  if (!(s.replan_distance >= 0.0) || !(s.replan_landing >= 0.0)) {
    return "replan: tolerances must be ≥ 0";
  }
  if (s.max_plans < 1) return "max_plans: must be ≥ 1";
  if (s.retry_frames < 1) return "retry_frames: must be ≥ 1";
  if (!(s.first_plan_sd > 0.0) || !(s.first_plan_deadline >= 0.0)) {
    return "first_plan: the deviation must be > 0 and the deadline ≥ 0";
  }
  return {};
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

EstimateError median_error(const std::vector<EstimateError>& errors) {
  std::vector<double> p, v, w;
  for (const auto& e : errors) {
    p.push_back(e.position);
    v.push_back(e.velocity);
    w.push_back(e.spin);
  }
  return EstimateError{quantile(p, 0.5), quantile(v, 0.5), quantile(w, 0.5)};
}

namespace {

using physics::BallState;

// plan_strike, recorded in the turn's history (timed with the config's clock when it has one).
planner::StrikePlan plan_and_record(const RobotTurnConfig& config,
                                    const planner::PlanRequest& request, double time,
                                    double origin, int frames, RobotTurn* turn,
                                    const planner::StrikeModel* model = nullptr) {
  const double begin = config.clock ? config.clock() : 0.0;
  planner::StrikePlan plan =
      planner::plan_strike(model != nullptr ? *model : config.model, request);
  PlanStep step;
  step.time = time;
  step.origin = origin;
  step.frames = frames;
  step.racket = request.robot ? request.robot->racket : robot::RacketState{};
  step.feasible = plan.feasible;  // with a racket state, a feasible plan carries its motion
  step.motion = plan.motion;
  step.evaluations = plan.evaluations;
  step.wall_time = config.clock ? config.clock() - begin : 0.0;
  turn->history.push_back(std::move(step));
  ++turn->plans;
  turn->evaluations += plan.evaluations;
  return plan;
}
using physics::Vec3;

// The strategy's intent with the coach's terms appended (at most kMaxObjectives in all).
ShotIntent choose_intent(const RobotTurnConfig& config, const RallyContext& context,
                         const BallState& incoming, const ShotChooser& strategy, Rng& rng) {
  RallyContext seen = context;
  seen.incoming = incoming;
  ShotIntent intent = strategy.choose(seen, rng);
  for (const auto& term : config.coach_objectives) {
    if (intent.objectives.size() >= planner::kMaxObjectives) break;
    intent.objectives.push_back(term);
  }
  return intent;
}

// Where the racket must be at the strike: the world's meeting point when the plan carries a
// compensation that lands, else the linear model's.
Vec3 meeting_point(const planner::StrikePlan& plan) {
  return plan.compensation && plan.compensation->world.lands
             ? plan.compensation->world.before.position
             : plan.outcome.before.position;
}

// A replan that corrects `warm` (a strike already planned, in the request's time frame): the
// correction is kept whenever it is feasible, however far its target, and the full search runs
// only when it finds nothing feasible (measured in docs/speed-2.md: as many points won, 1.1× the
// rallies per second).
void correct_from(const planner::StrikeVector& warm, planner::PlanRequest* request) {
  request->warm_start = warm;
  request->options.local_first = true;
  request->options.local_tolerance = std::numeric_limits<double>::infinity();
}

// A plan's strike with its time `time_shift` later (moved from the plan's t = 0 to another's).
robot::Strike strike_of(const planner::StrikePlan& plan, double time_shift) {
  robot::Strike s;
  s.time = plan.strike[0] + time_shift;
  s.position = meeting_point(plan);
  s.velocity = planner::strike_velocity(plan.strike);
  s.angles = planner::strike_angles(plan.strike);
  return s;
}

// The error at the strike of the state `origin` (at flight time `origin_time`) flown in the
// nominal world to the strike's flight time, against the true ball then.
EstimateError error_at(const planner::StrikeModel& model, const BallState& origin,
                       double origin_time, double strike_time, const IncomingFlight& incoming) {
  const BallState believed =
      physics::WorldFlight(model.world, origin).state_at(strike_time - origin_time);
  const BallState truth = physics::sample(incoming.trajectory, incoming.sim, {strike_time}).front();
  EstimateError e;
  e.position = (believed.position - truth.position).norm();
  e.velocity = (believed.velocity - truth.velocity).norm();
  e.spin = (believed.spin - truth.spin).norm();
  return e;
}

// The state mode: two direct observations (robot_turn.hpp). Fills the plan-related members of
// `turn`; times on the flight clock.
void state_turn(const RobotTurnConfig& config, const IncomingFlight& incoming,
                const RallyContext& context, const ShotChooser& strategy,
                const TurnStreams& streams, RobotTurn* turn) {
  const planner::StrikeModel& model = config.model;
  const auto& bounce_event = incoming.trajectory.events[incoming.bounce];
  const double bounce_time = bounce_event.time;
  planner::PlannerOptions options = config.planner;
  options.seed = streams.planner.next_u64();

  const BallState launch_observed = world::observe(incoming.trajectory.segments.front().start,
                                                   config.sensing.state, streams.sensor);
  physics::SimulationParams sim;
  if (options.compensate) {
    sim.model = physics::FlightModelKind::kWorld;  // the world at nominal coefficients
    sim.world = model.world;
  } else {
    sim.model = physics::FlightModelKind::kPlanner;
    sim.linear = model.flight;
  }
  sim.table = model.table;
  sim.duration = 3.0;
  const physics::Trajectory predicted = physics::simulate(launch_observed, sim);
  bool has_prediction = false;
  BallState predicted_bounce;
  double predicted_time = 0.0;
  if (predicted.events.size() > incoming.bounce) {
    const auto& e = predicted.events[incoming.bounce];
    has_prediction = e.type == physics::TrajectoryEvent::Type::kBounce && e.on_table &&
                     e.side == physics::Side::kRobot;
    if (has_prediction) {
      predicted_bounce = e.state;
      predicted_time = e.time;
    }
  }
  const BallState bounce_observed =
      world::observe(bounce_event.state, config.sensing.state, streams.sensor);
  turn->intent = choose_intent(config, context, has_prediction ? predicted_bounce : bounce_observed,
                               strategy, streams.strategy);
  turn->chose = true;
  turn->observed = bounce_observed;
  turn->observed_bounce_time = bounce_time;

  planner::PlanRequest request;
  request.target = turn->intent.target;
  request.objectives = turn->intent.objectives;
  request.options = options;
  robot::RacketState at_bounce;
  at_bounce.position = model.robot.ready;
  planner::StrikePlan first;
  if (has_prediction) {
    request.ball = predicted_bounce;
    request.robot = planner::RobotStart{at_bounce, predicted_time};
    first = plan_and_record(config, request, 0.0, predicted_time, 0, turn);
    if (first.feasible) {  // plan_strike: a feasible plan with a racket state has its motion
      first.motion->state_at(bounce_time, &at_bounce.position, &at_bounce.velocity, nullptr);
      // The wrist's move is short (≤ 0.1 s for 30°) and starts at once, so by the bounce it is
      // almost always at rest at the first strike's angles, which the replan assumes.
      first.motion->angles_at(bounce_time, &at_bounce.angles, nullptr);
    }
  }
  request.ball = bounce_observed;
  if (first.feasible) {
    // The first strike, its time moved into the real bounce's frame.
    planner::StrikeVector warm = first.strike;
    warm[0] += predicted_time - bounce_time;
    correct_from(warm, &request);
  }
  request.robot = planner::RobotStart{at_bounce, 0.0};
  planner::StrikePlan replan = plan_and_record(config, request, bounce_time, bounce_time, 0, turn);
  const bool first_usable = first.feasible;
  const bool replan_feasible = replan.feasible;
  if (first_usable) turn->history.front().adopted = true;  // the racket moves on it
  if (replan_feasible) {
    turn->history.back().adopted = true;
    turn->replanned = first_usable;
    turn->plan = std::move(replan);
    turn->feasible = true;
    turn->strike = strike_of(turn->plan, 0.0);
  } else if (first_usable) {
    // Carry on with the first strike: its time was counted from the predicted bounce.
    turn->plan = std::move(first);
    turn->feasible = true;
    turn->strike = strike_of(turn->plan, predicted_time - bounce_time);
  } else {
    turn->plan = std::move(replan);
  }
  if (turn->feasible) {
    // The state it struck from: the observation at the bounce, or the prediction it planned on.
    const BallState& from = replan_feasible ? bounce_observed : predicted_bounce;
    turn->error = error_at(model, from, replan_feasible ? bounce_time : predicted_time,
                           bounce_time + turn->strike.time, incoming);
  }
}

// What the robot believes a swing does: `swing` (its time from `from`'s) executed in the nominal
// world on the estimated ball `from`, as the world would execute it (the racket where the swing
// puts it, so an estimate that moved shows as a meeting off the racket's centre or at another
// moment).
struct Believed {
  bool lands = false;   // hit, no net, landed on the opponent's half
  double offset = 0.0;  // the meeting's distance from the racket's centre [m]
  planner::Vec2 landing = planner::Vec2::Zero();
  double error = std::numeric_limits<double>::infinity();  // from the target; +∞ unless lands
};

// A swing believed to meet the ball `offset` from the racket's centre and, when it `lands` (on
// the opponent's half), to land at `landing`.
Believed belief(bool lands, double offset, const planner::Vec2& landing,
                const planner::Vec2& target) {
  Believed b;
  b.offset = offset;
  b.lands = lands;
  if (lands) {
    b.landing = landing;
    b.error = (landing - target).norm();
  }
  return b;
}

Believed believe(const planner::StrikeModel& model, const BallState& from,
                 const robot::Strike& swing, const planner::Vec2& target) {
  const world::WorldCoefficients nominal{model.world, model.table_contact, model.racket};
  const world::ExecutedStrike e =
      world::execute_strike(nominal, from, swing, model.table, world::kRacketRadius, false);
  return belief(e.hit && e.landed && e.on_opponent_half, e.offset, e.landing, target);
}

// What the robot believes a plan it has just made does, on the estimate it was made from: its
// compensation's prediction, when it has one that lands. That is believe() on the same ball and
// swing (the same nominal world, the ball meeting the racket's centre at the strike time, so at
// no offset), without flying it again.
Believed believe_plan(const planner::StrikeModel& model, const BallState& from,
                      const planner::StrikePlan& plan, const planner::Vec2& target) {
  if (!plan.compensation || !plan.compensation->world.lands) {
    return believe(model, from, strike_of(plan, 0.0), target);
  }
  const planner::Vec2& landing = plan.compensation->world.landing;
  return belief(model.table.on_opponent_half(landing.x(), landing.y()), 0.0, landing, target);
}

// An estimate of the ball at a plan's t = 0 (just after the bounce, or a moment after it).
struct Knowledge {
  BallState from;       // the mean
  double origin = 0.0;  // its time [s, flight clock]
  int frames = 0;       // frames behind it
};

// The camera mode's current plan and what the robot believed it would do when it made it.
struct Current {
  planner::StrikePlan plan;
  double made = 0.0;     // when it was made [s, flight clock]: the motion's t = 0
  double origin = 0.0;   // its t = 0 [s, flight clock]
  Knowledge checked;     // the estimate the swing was last checked against (or planned from)
  Believed believed;     // the swing's outcome then
  double strike() const { return origin + plan.strike[0]; }  // [s, flight clock]
};

// The model with its sensitivity σ widened by the estimate's uncertainty (SensingConfig::
// widen_sensitivity): the position's deviation along the path over the speed as timing, the
// velocity's deviation per axis added to the racket velocity's, in quadrature.
planner::StrikeModel widen(const planner::StrikeModel& model, const perception::Estimate& e) {
  planner::StrikeModel m = model;
  const double speed = e.state.velocity.norm();
  if (speed > 0.5) {
    const Vec3 along = e.state.velocity / speed;
    const double along_sd =
        std::sqrt(std::max(along.dot(e.covariance.block<3, 3>(0, 0) * along), 0.0));
    m.sensitivity_sigma[0] = std::hypot(m.sensitivity_sigma[0], along_sd / speed);
  }
  for (int k = 0; k < 3; ++k) {
    m.sensitivity_sigma[1 + k] =
        std::hypot(m.sensitivity_sigma[1 + k], std::sqrt(std::max(e.covariance(3 + k, 3 + k), 0.0)));
  }
  return m;
}

perception::FilterParams filter_params(const RobotTurnConfig& config) {
  perception::FilterParams p;
  p.flight = config.model.world;
  p.table_contact = config.model.table_contact;
  p.table = config.model.table;
  // The filter's measurement noise has a floor: a perfect camera (σ = 0) would make the update
  // singular; 0.1 mm is far below anything the planner can use.
  p.sigma = std::max(config.sensing.camera.sigma, 1e-4);
  p.kind = config.sensing.filter;
  // RK4 steps of a frame period (5 ms at 200 Hz) rather than 1 ms: the flight's time scale is
  // about a second (1 / (kd·|v|)), so RK4's error at 5 ms is ~1e-10 of the state, and the
  // robot's predictions to the bounce and beyond cost a fifth.
  p.step = 0.005;
  // The forecasts to the bounce, asked at every frame, in 50 ms steps: within 1.1e-6 m and
  // 1.7e-7 s of 5 ms ones (ball_filter_test), over a thousand times inside the camera's noise, at
  // a tenth of the steps. 1.07–1.08× the camera match's speed of 20 ms ones (docs/speed-2.md).
  p.forecast_step = 0.05;
  return p;
}

void camera_turn(const RobotTurnConfig& config, const IncomingFlight& incoming,
                 const RallyContext& context, const ShotChooser& strategy,
                 const TurnStreams& streams, RobotTurn* turn) {
  const planner::StrikeModel& model = config.model;
  const SensingConfig& sensing = config.sensing;
  const double bounce_time = incoming.trajectory.events[incoming.bounce].time;
  planner::PlannerOptions options = config.planner;
  const std::uint64_t seed = streams.planner.next_u64();
  // Frames until the ball has surely left the robot's reach (the workspace ends well within a
  // second of the bounce); the ones after the swing are taken (drawn) but not used.
  const std::vector<world::Frame> frames = world::take_frames(
      incoming.trajectory, incoming.sim, bounce_time + 1.0, sensing.camera, streams.sensor);
  perception::BallFilter filter(filter_params(config));
  std::optional<Current> current;
  std::optional<double> seen_bounce;          // the filter's last bounce, looked at
  std::optional<perception::Estimate> own_bounce;  // just after the bounce on the robot's half
  planner::StrikePlan last_tried;
  bool tried = false;
  int retry_at = 0;  // the frame count from which a failed first plan is tried again
  bool skip_forecast = false;  // the next frame's gate fails without a forecast (below)
  for (const world::Frame& frame : frames) {
    const double now = frame.time_available;
    if (current && now > current->strike() - sensing.commit_time) break;  // committed: swing
    filter.add_frame(frame);
    turn->frames_seen.push_back(frame);
    if (filter.ready()) {
      const perception::Estimate e = filter.estimate();
      TrackPoint point;
      point.time = e.time;
      point.position = e.state.position;
      point.sd = e.covariance.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt();
      turn->track.push_back(point);
    }
    if (!filter.ready() || turn->plans >= sensing.max_plans) continue;
    if (!current && tried && filter.frames() < retry_at) continue;
    // The bounce the robot plays is on its half (a serve bounces on the sender's half first).
    if (filter.bounce_time() != seen_bounce) {
      seen_bounce = filter.bounce_time();
      const perception::Estimate at = filter.estimate_at(*seen_bounce);
      if (at.state.position.y() < 0.0) own_bounce = at;
    }
    // The plan's t = 0: just after that bounce while it is ahead, else now.
    double origin = now;
    BallState from;
    const auto ahead = own_bounce ? std::nullopt : filter.mean_after_next_bounce();
    if (ahead && ahead->first > now) {
      if (!(ahead->second.position.y() < 0.0)) continue;  // the sender's half first: wait
      origin = ahead->first;
      from = ahead->second;
    } else if (own_bounce || (ahead && ahead->second.position.y() < 0.0)) {
      from = filter.mean_at(now);  // the bounce is behind (or within the latency)
    } else {
      continue;  // no bounce on the robot's half seen or predicted: wait for frames
    }
    if (!current && origin > now + sensing.first_plan_deadline) {
      // The forecast (18 sigma points flown through the bounce) is the frame's dearest step
      // before the first plan. While its deviation is over twice first_plan_sd the next frame
      // does not forecast: the deviation falls by a few per cent a frame (in the seed-5 camera
      // match, 0 of 2,449 frames went from over twice first_plan_sd to at most it in one frame),
      // so that frame would fail the gate too.
      if (skip_forecast) {
        skip_forecast = false;
        continue;
      }
      const auto after = filter.estimate_after_bounce();
      const double sd = after ? std::sqrt(after->covariance.diagonal().head<3>().maxCoeff()) : 1.0;
      if (!(sd <= sensing.first_plan_sd)) {  // not yet worth moving on
        skip_forecast = !(sd <= 2.0 * sensing.first_plan_sd);
        continue;
      }
    }
    if (!turn->chose) {
      turn->intent = choose_intent(config, context, from, strategy, streams.strategy);
      turn->chose = true;
    }
    // The racket now: on the current plan's motion, or at rest at the ready pose.
    robot::RacketState racket;
    racket.position = model.robot.ready;
    // The current swing on the new estimate (when there is one): a new plan replaces it only
    // when it is believed to land nearer the target.
    std::optional<Believed> still;
    if (current) {
      // What the robot knows now is what the swing it will make is checked against.
      current->checked = Knowledge{from, origin, filter.frames()};
      const double t = now - current->made;
      planner::Vec2 rates = planner::Vec2::Zero();
      current->plan.motion->state_at(t, &racket.position, &racket.velocity, nullptr);
      current->plan.motion->angles_at(t, &racket.angles, &rates);
      // The wrist replans only at rest (its moves are rest to rest, ≤ 0.1 s): while it turns,
      // the swing is not checked either (a check that finds it off could not act).
      if (rates.norm() > 0.0) continue;
      const Believed b = believe(model, from, strike_of(current->plan, current->origin - origin),
                                 turn->intent.target);
      const bool fits = b.lands && b.offset <= current->believed.offset + sensing.replan_distance &&
                        (b.landing - current->believed.landing).norm() <= sensing.replan_landing;
      if (fits) continue;
      still = b;
    }
    planner::PlanRequest request;
    request.ball = from;
    request.target = turn->intent.target;
    request.objectives = turn->intent.objectives;
    request.options = options;
    request.options.seed = seed + static_cast<std::uint64_t>(turn->plans);
    request.robot = planner::RobotStart{racket, origin - now};
    if (current) {
      planner::StrikeVector warm = current->plan.strike;
      warm[0] = current->strike() - origin;
      correct_from(warm, &request);
    }
    std::optional<planner::StrikeModel> widened;
    if (sensing.widen_sensitivity) widened = widen(model, filter.estimate());
    planner::StrikePlan plan = plan_and_record(config, request, now, origin, filter.frames(), turn,
                                               widened ? &*widened : nullptr);
    if (!plan.feasible || !plan.motion) {
      last_tried = std::move(plan);
      tried = true;
      retry_at = filter.frames() + sensing.retry_frames;
      continue;  // carry on with the current plan, if any
    }
    const Believed b = believe_plan(model, from, plan, turn->intent.target);
    if (still && !(b.error < still->error)) {
      // The swing in force does better from here: keep it, and measure the next frames' drift
      // from what it does now.
      current->believed = *still;
      continue;
    }
    Current next;
    next.made = now;
    next.origin = origin;
    next.checked = Knowledge{from, origin, filter.frames()};
    next.believed = b;
    next.plan = std::move(plan);
    turn->history.back().adopted = true;
    turn->replanned = current.has_value();
    current = std::move(next);
  }
  turn->frames = current ? current->checked.frames : filter.frames();
  if (own_bounce) {
    // Its last estimate of the ball just after the bounce (retrodicted over the frames since).
    const perception::Estimate at = filter.estimate_at(own_bounce->time);
    turn->observed = at.state;
    turn->observed_bounce_time = at.time;
  } else if (current) {
    turn->observed = current->checked.from;  // the predicted bounce it last checked
    turn->observed_bounce_time = current->checked.origin;
  }
  if (!current) {
    if (tried) turn->plan = std::move(last_tried);
    else turn->plan.reason = turn->chose ? "no plan" : "no estimate of a bounce on the robot's half";
    return;
  }
  turn->feasible = true;
  turn->strike = strike_of(current->plan, current->origin - bounce_time);
  turn->error = error_at(model, current->checked.from, current->checked.origin, current->strike(),
                         incoming);
  turn->plan = std::move(current->plan);
}

}  // namespace

RobotTurn robot_turn(const RobotTurnConfig& config, const IncomingFlight& incoming,
                     const RallyContext& context, const ShotChooser& strategy,
                     const TurnStreams& streams) {
  RobotTurn turn;
  turn.sensing = config.sensing.mode;
  if (config.sensing.mode == Sensing::kCamera) {
    camera_turn(config, incoming, context, strategy, streams, &turn);
  } else {
    state_turn(config, incoming, context, strategy, streams, &turn);
  }
  if (!turn.feasible) return turn;
  const robot::Strike actual = robot::apply(
      robot::with_wrist_errors(config.actuator, config.model.robot), streams.actuator, turn.strike);
  turn.executed = true;
  turn.result = world::execute_strike(config.truth,
                                      incoming.trajectory.events[incoming.bounce].state, actual,
                                      config.model.table);
  if (turn.result.hit && turn.result.landed) {
    turn.error_to_target = (turn.result.landing - turn.intent.target).norm();
    turn.returned = turn.result.on_opponent_half;
  }
  return turn;
}

}  // namespace pingpong::match
