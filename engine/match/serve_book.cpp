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

ServeBook::ServeBook(planner::StrikeModel model, planner::PlannerOptions options, double cell)
    : model_(std::move(model)), options_(options), cell_(cell) {
  if (!(cell >= 0.01 && cell <= 1.0)) {
    throw std::invalid_argument("serve book: cell must be a finite size in [0.01, 1] m (got " +
                                std::to_string(cell) + ")");
  }
  options_.serve = true;
  options_.local_first = false;  // a cell's serve is searched in full
  options_.seed = 0;             // each cell has its own (plan_cell)
}

std::shared_ptr<ServeBook> ServeBook::for_match(const MatchConfig& config) {
  return std::make_shared<ServeBook>(planning_model(config), config.planner);
}

// The cells tile the half exactly: as many as `cell_` needs across and along, each a little
// smaller than `cell_` if the table's size is not a multiple of it, so every centre is on it.
std::pair<int, int> ServeBook::cell_of(const planner::Vec2& target) const {
  const physics::TableParams& t = model_.table;
  const int nx = static_cast<int>(std::ceil(t.width / cell_));
  const int ny = static_cast<int>(std::ceil(t.half_length() / cell_));
  // Clamped before the cast, which a NaN or a far target would make undefined (NaN: cell 0).
  auto index = [](double u, int n) {
    const double k = std::floor(u);
    return k >= 0.0 ? static_cast<int>(std::min(k, static_cast<double>(n - 1))) : 0;
  };
  return {index((target.x() + t.half_width()) / (t.width / nx), nx),
          index(target.y() / (t.half_length() / ny), ny)};
}

planner::Vec2 ServeBook::centre_of(std::pair<int, int> cell) const {
  const physics::TableParams& t = model_.table;
  const double wx = t.width / std::ceil(t.width / cell_);
  const double wy = t.half_length() / std::ceil(t.half_length() / cell_);
  return planner::Vec2(-t.half_width() + (cell.first + 0.5) * wx, (cell.second + 0.5) * wy);
}

std::size_t ServeBook::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

std::optional<planner::StrikeVector> ServeBook::serve_for(
    const planner::Vec2& target, const std::vector<planner::Objective>& objectives) {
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
  planner::PlanRequest request;
  request.ball = robot_toss(centre, model_.flight.g);
  request.target = centre;
  request.objectives = objectives;
  request.options = options_;
  request.options.seed = mix(kBookSeed ^ (static_cast<std::uint64_t>(cell.first) << 32) ^
                             static_cast<std::uint64_t>(cell.second));
  planner::RobotStart start;  // at rest at the ready pose, as every serve starts
  start.racket.position = model_.robot.ready;
  request.robot = start;
  const planner::StrikePlan plan = planner::plan_strike(model_, request);
  if (!plan.feasible) return std::nullopt;
  return plan.strike;
}

}  // namespace pingpong::match
