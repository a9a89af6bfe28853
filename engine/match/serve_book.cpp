#include "engine/match/serve_book.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/match/match.hpp"

namespace pingpong::match {

namespace {

constexpr std::uint64_t kBookSeed = 0x5345'5256'4542'4f4fULL;  // each cell's seed mixes this in

// SplitMix64's finaliser: a cell's seed from its indices, far from every other cell's.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

physics::BallState robot_toss(const planner::Vec2& target, double gravity) {
  physics::BallState toss;
  toss.position = physics::Vec3(std::clamp(target.x(), -kRobotTossMaxX, kRobotTossMaxX),
                                kRobotTossY, kRobotTossZ);
  toss.velocity = physics::Vec3(0.0, 0.0, std::sqrt(2.0 * gravity * kRobotTossHeight));
  return toss;
}

planner::PlanRequest serve_request(const planner::StrikeModel& model,
                                   const physics::BallState& ball, const planner::Vec2& target,
                                   const std::vector<planner::Objective>& objectives,
                                   const planner::PlannerOptions& options, std::uint64_t seed) {
  planner::PlanRequest request;
  request.ball = ball;
  request.target = target;
  request.objectives = objectives;
  request.options = options;
  request.options.serve = true;
  request.options.seed = seed;
  planner::RobotStart start;  // at rest at the ready pose
  start.racket.position = model.robot.ready;
  request.robot = start;
  return request;
}

// The cells tile the half exactly: as many as `cell` needs across and along, each a little
// smaller than `cell` if the table's size is not a multiple of it, so every centre is on it.
ServeBook::ServeBook(planner::StrikeModel model, planner::PlannerOptions options, double cell)
    : model_(std::move(model)), options_(options), cell_(cell) {
  if (!(cell >= 0.01 && cell <= 1.0)) {
    throw std::invalid_argument("serve book: cell must be a finite size in [0.01, 1] m (got " +
                                std::to_string(cell) + ")");
  }
  const physics::TableParams& t = model_.table;
  nx_ = static_cast<int>(std::ceil(t.width / cell));
  ny_ = static_cast<int>(std::ceil(t.half_length() / cell));
  wx_ = t.width / nx_;
  wy_ = t.half_length() / ny_;
  options_.serve = true;
  options_.local_first = false;  // a cell's serve is searched in full
  options_.seed = 0;             // each cell has its own (plan_cell)
}

std::shared_ptr<ServeBook> ServeBook::for_match(const MatchConfig& config) {
  return std::make_shared<ServeBook>(planning_model(config), config.planner);
}

std::pair<int, int> ServeBook::cell_of(const planner::Vec2& target) const {
  // Clamped before the cast, which a NaN or a far target would make undefined (NaN: cell 0).
  auto index = [](double u, int n) {
    const double k = std::floor(u);
    return k >= 0.0 ? static_cast<int>(std::min(k, static_cast<double>(n - 1))) : 0;
  };
  return {index((target.x() + model_.table.half_width()) / wx_, nx_), index(target.y() / wy_, ny_)};
}

planner::Vec2 ServeBook::centre_of(std::pair<int, int> cell) const {
  return planner::Vec2(-model_.table.half_width() + (cell.first + 0.5) * wx_,
                       (cell.second + 0.5) * wy_);
}

bool ServeBook::fits(const planner::StrikeModel& model,
                     const planner::PlannerOptions& options) const {
  planner::PlannerOptions own = options;
  own.serve = options_.serve;
  own.local_first = options_.local_first;
  own.seed = options_.seed;
  return cell_ == kDefaultCell && model == model_ && own == options_;
}

std::size_t ServeBook::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

std::optional<planner::StrikeVector> ServeBook::serve_for(
    const planner::Vec2& target, const std::vector<planner::Objective>& objectives) {
  if (options_.refine_iterations <= 0) return std::nullopt;
  if (!planner::target_is_valid(model_.table, target)) return std::nullopt;
  const std::pair<int, int> cell = cell_of(target);
  Terms terms;
  terms.reserve(objectives.size());
  for (const planner::Objective& o : objectives) {
    terms.emplace_back(static_cast<int>(o.quantity), static_cast<int>(o.goal),
                       std::bit_cast<std::uint64_t>(o.weight));
  }
  Key key{cell.first, cell.second, std::move(terms)};
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = entries_.find(key); it != entries_.end()) return it->second;
  }
  // Planned outside the lock: another match's serve need not wait for this one's. Whoever stores
  // first wins; the other's plan is the same.
  std::optional<planner::StrikeVector> serve = plan_cell(cell, objectives);
  const std::lock_guard<std::mutex> lock(mutex_);
  return entries_.emplace(std::move(key), serve).first->second;
}

std::optional<planner::StrikeVector> ServeBook::plan_cell(
    std::pair<int, int> cell, const std::vector<planner::Objective>& objectives) const {
  const planner::Vec2 centre = centre_of(cell);
  const std::uint64_t seed = mix(kBookSeed ^ (static_cast<std::uint64_t>(cell.first) << 32) ^
                                 static_cast<std::uint64_t>(cell.second));
  const planner::StrikePlan plan =
      planner::plan_strike(model_, serve_request(model_, robot_toss(centre, model_.flight.g),
                                                 centre, objectives, options_, seed));
  if (!plan.feasible) return std::nullopt;
  return plan.strike;
}

}  // namespace pingpong::match
