// The strike cost of MODEL §6 and §8: feasibility rules and objective terms for a strike
// p = (T, v_xr, v_yr, v_zr, ψ, θ), evaluated on the planner's closed-form flight model. For the
// paper's robot (no wrist) ψ = θ = 0 and the search runs over the first four components only.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <span>
#include <string_view>

#include <Eigen/Core>

#include "engine/physics/linear_flight.hpp"
#include "engine/physics/types.hpp"
#include "engine/robot/motion.hpp"
#include "engine/robot/robot.hpp"

namespace pingpong::planner {

using physics::BallState;
using physics::Vec3;
using Vec2 = Eigen::Vector2d;
// (T [s], v_xr, v_yr, v_zr [m/s], ψ, θ [rad]): the wrist robot's decision vector (MODEL §8);
// the paper's robot uses the first four, with ψ = θ = 0.
using StrikeVector = Eigen::Matrix<double, 6, 1>;
inline constexpr int kPaperDims = 4;
inline constexpr int kWristDims = 6;
inline StrikeVector make_strike(double T, const Vec3& velocity, double yaw = 0.0,
                                double pitch = 0.0) {
  StrikeVector p;
  p << T, velocity.x(), velocity.y(), velocity.z(), yaw, pitch;
  return p;
}
inline StrikeVector make_strike(double T, double vx, double vy, double vz, double yaw = 0.0,
                                double pitch = 0.0) {
  return make_strike(T, Vec3(vx, vy, vz), yaw, pitch);
}
inline Vec3 strike_velocity(const StrikeVector& p) { return p.segment<3>(1); }
inline robot::Vec2 strike_angles(const StrikeVector& p) { return p.tail<2>(); }

// The racket centre's reach (MODEL §6 rule 1): one definition, the robot's.
using Workspace = robot::Workspace;

// Where the robot's racket is now and how long until t = 0 (MODEL §6 rule 5).
struct RobotStart {
  robot::RacketState racket;  // position [m] and velocity [m/s] now
  double lead_time = 0.0;     // [s] from now until t = 0 (the ball's state's time)
};

// Everything about the world the planner believes in.
struct StrikeModel {
  physics::LinearFlightParams flight;
  physics::WorldFlightParams world;  // the world model at nominal coefficients (compensation)
  physics::ContactParams racket = physics::kRacketContact;
  physics::ContactParams table_contact = physics::kTableContact;  // the serve's own-half bounce
  physics::TableParams table;
  // The robot: its workspace is rule 1's reach, its limits rule 5's when the racket's state is
  // given (there is no second copy of the workspace to keep in step).
  robot::RobotModel robot;
  double max_racket_speed = 4.0;   // per component, |v_ir| ≤ this [m/s] (rule 2)
  double max_flight_time = 3.0;    // the struck ball must land within this [s] (rule 4)
  // The actuator's standard deviations behind the `sensitivity` quantity: strike timing [s],
  // racket velocity per axis [m/s] and, for the wrist, the face's angles [rad]. First order, the
  // landing's spread is ‖J·diag(σ)‖_F with J the landing's Jacobian with respect to the strike
  // vector's searched components. The angles' σ are the robot's wrist errors (set from
  // robot.wrist by with_robot).
  StrikeVector sensitivity_sigma = make_strike(0.002, Vec3(0.05, 0.05, 0.05), 0.005, 0.005);

  // Member by member (a serve book checks that it was made for the match's model).
  bool operator==(const StrikeModel&) const = default;
};

// The model with `robot` as its robot, and the wrist's angle errors in the sensitivity's σ.
StrikeModel with_robot(StrikeModel model, const robot::RobotModel& robot);

enum class Quantity {
  kLandingSpeed, kLandingVy, kLandingVz, kSpin, kSpinX, kSpinY, kSpinZ, kSpinXY, kMaxHeight,
  kNetClearance, kFlightTime,
  kSensitivity,  // the landing's spread from actuator error: ‖J·diag(σ)‖ [m] (see StrikeModel)
};
inline constexpr Quantity kLastQuantity = Quantity::kSensitivity;
enum class Goal { kMax, kMin };

// One objective term: `max` adds weight / q, `min` adds weight · q (MODEL §6).
struct Objective {
  Quantity quantity = Quantity::kLandingSpeed;
  Goal goal = Goal::kMax;
  double weight = 0.0;
};

inline constexpr std::size_t kMaxObjectives = 16;

std::string_view to_string(Quantity q);
bool parse_quantity(std::string_view name, Quantity* out);

// Why a strike is not feasible, from farthest to nearest to feasible.
enum class Infeasibility {
  kNone,
  kOutOfReach,      // rule 1: the ball is not in the workspace at T
  kRacketTooFast,   // rule 2: a racket velocity component is over its limit
  kNotApproaching,  // rule 3: the ball does not approach the racket
  kRobotLimit,      // rule 5: the robot cannot move there in time within its limits
  kNoLanding,       // rule 4: it does not land within max_flight_time
  kNet,             // rule 4: it hits the net
  kIllegalLanding,  // an invalid target was asked for and the landing is off the opponent's half
};
std::string_view to_string(Infeasibility why);

// d landing / d p: the landing's first-order change per strike component (columns beyond the
// searched ones are zero) [m per unit of the component].
using LandingJacobian = Eigen::Matrix<double, 2, 6>;

// The full story of one strike.
struct StrikeOutcome {
  Infeasibility infeasibility = Infeasibility::kNone;
  double violation = 0.0;      // how far from feasible, in the rule's own unit (≥ 0)
  robot::Feasibility robot;    // rule 5's verdict (feasible when no racket state is given)
  BallState before;            // the ball at T, just before the strike
  BallState after;             // just after the strike
  Vec3 normal = Vec3::UnitY(); // the racket face's normal n(ψ, θ) (MODEL §8)
  Vec2 landing = Vec2::Zero(); // where the struck ball first meets z = 0 [m]
  Vec3 landing_velocity = Vec3::Zero();
  double flight_time = 0.0;    // strike to landing [s]
  double max_height = 0.0;     // highest z between strike and landing [m]
  bool crosses_net = false;    // crosses y = 0 before landing
  double net_clearance = 0.0;  // z − h_net where it crosses y = 0 [m] (0 when it does not)
  double sensitivity = 0.0;    // landing spread from actuator error [m] (when asked for)
  double error = 0.0;          // landing distance from the target [m]
  double terms = 0.0;          // the objective terms' sum
  double cost = 0.0;           // error + terms for a feasible strike
  // The landing's Jacobian by the flights' tangents, when has_jacobian (linearized(), or as a
  // by-product of the sensitivity's tangents).
  bool has_jacobian = false;
  LandingJacobian jacobian = LandingJacobian::Zero();
  bool feasible() const { return infeasibility == Infeasibility::kNone; }
};

// The value of quantity `q` for a (feasible) strike outcome.
double quantity_value(Quantity q, const StrikeOutcome& o);

// How an infeasible strike is costed.
enum class InfeasiblePolicy {
  kInfinity,  // +∞, as published
  kRanked,    // a large base per rule (earlier rules cost more) plus the violation, so that the
              // swarm is pulled towards feasibility instead of seeing a flat plateau
};

class StrikeProblem {
 public:
  StrikeProblem(const StrikeModel& model, const BallState& incoming, const Vec2& target,
                std::span<const Objective> objectives, bool require_legal_landing,
                InfeasiblePolicy policy, std::optional<RobotStart> robot_start = std::nullopt,
                bool serve = false);

  // The times the ball is inside the workspace, before any second bounce: the search box for T.
  bool has_window() const { return t_max_ > t_min_; }
  double window_begin() const { return t_min_; }
  double window_end() const { return t_max_; }
  StrikeVector lower() const;  // ψ, θ bounds are 0 without a wrist
  StrikeVector upper() const;
  // The racket face's normal for strike `p`: n(ψ, θ), or exactly +ŷ without a wrist.
  Vec3 normal(const StrikeVector& p) const;

  // The hot path: the cost of one strike, allocating nothing.
  double cost(const StrikeVector& p) const;
  // The same when it is below `cutoff`; otherwise some value ≥ cutoff that is ≤ the cost (the
  // cost without its sensitivity terms, whose finite differences are most of a match plan's
  // price: a strike that cannot beat the cutoff is not worth them). What a search that only asks
  // "is it better than this?" calls: it decides exactly as with cost(p).
  double cost(const StrikeVector& p, double cutoff) const;
  // Everything about one strike (max height included); `cost` equals evaluate(p).cost or the
  // infeasible cost of the policy.
  StrikeOutcome evaluate(const StrikeVector& p) const;
  // The same without the apex unless an objective needs it (max_height is then the strike's
  // height): what the refinement's finite differences and the restarts' checks read.
  StrikeOutcome outcome(const StrikeVector& p) const;
  // outcome(p) when its cost is below `cutoff`; otherwise a feasible outcome may hold the lower
  // bound of cost(p, cutoff) as its cost and terms, with sensitivity NaN.
  StrikeOutcome outcome(const StrikeVector& p, double cutoff) const;
  // outcome(p, cutoff) with the landing's Jacobian (has_jacobian) wherever the outcome is
  // feasible, exact (not cut off) and its tangents are available: what a Gauss–Newton step
  // reads instead of 2N finite-difference evaluations.
  StrikeOutcome linearized(const StrikeVector& p,
                           double cutoff = std::numeric_limits<double>::infinity()) const;
  double infeasible_cost(Infeasibility why, double violation) const;

  const StrikeModel& model() const { return model_; }
  const Vec2& target() const { return target_; }
  const physics::LinearFlight& incoming() const { return incoming_; }
  const std::optional<RobotStart>& robot_start() const { return robot_start_; }
  bool requires_legal_landing() const { return require_legal_landing_; }
  bool serve() const { return serve_; }
  // How many components of the strike vector are searched: 4 (paper) or 6 (wrist).
  int dims() const { return model_.robot.has_wrist ? kWristDims : kPaperDims; }

 private:
  // `need_max_height`: compute the apex (only when an objective or the caller needs it).
  // `cutoff`: as cost(p, cutoff) (+∞: always exact).
  // `need_jacobian`: the landing's Jacobian too (StrikeOutcome::has_jacobian).
  void fly(const StrikeVector& p, bool need_max_height, bool need_sensitivity,
           StrikeOutcome* out, double cutoff = std::numeric_limits<double>::infinity(),
           bool need_jacobian = false) const;
  // The landing that counts alone (no rules checked; a serve's second): for the sensitivity's
  // finite differences, its flights' landing times near `t_first` and `t_second` (the
  // unperturbed strike's; t_second is a serve's second leg's).
  bool landing_only(const StrikeVector& p, double t_first, double t_second, Vec2* landing) const;

  StrikeModel model_;
  physics::LinearFlight incoming_;
  Vec2 target_;
  std::array<Objective, kMaxObjectives> objectives_{};
  std::size_t objective_count_ = 0;
  bool needs_max_height_ = false;
  bool needs_sensitivity_ = false;
  // Every sensitivity term adds ≥ 0 (weights ≥ 0), so the cost without them bounds it below.
  bool sensitivity_bounds_ = true;
  bool require_legal_landing_;
  bool serve_ = false;  // the robot's serve: the landing that counts is the second one
  InfeasiblePolicy policy_;
  std::optional<RobotStart> robot_start_;
  double t_min_ = 0.0, t_max_ = 0.0;
};

}  // namespace pingpong::planner
