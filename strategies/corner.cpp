// `corner`: one of the four corners of the opponent's half (two deep, two short), within a
// margin of the lines, preferring the corner farthest from where the opponent stands.
#include <array>
#include <memory>

#include "strategies/builtin.hpp"

namespace pingpong::strategies::detail {

namespace {

constexpr std::string_view kName = "corner";

const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> specs{
      {"margin", "distance of the corners from the side lines and (deep corners) the end line",
       0.2, 0.0, 0.5, "m"},
      {"depth_fraction",
       "the deep corners' distance from the net as a fraction of (half length - margin)", 1.0,
       0.3, 1.0, "-"},
      {"short_depth", "the short corners' distance from the net", 0.35, 0.05, 1.0, "m"},
      {"preference",
       "probability of the corner farthest from the opponent (otherwise one of the other three, "
       "uniformly)",
       0.8, 0.0, 1.0, "-"},
      {"speed_weight", "weight of a `max landing_speed` term (0: no term)", 0.0, 0.0, 100.0, "-"},
  };
  return specs;
}

class CornerStrategy final : public ConfiguredStrategy {
 public:
  explicit CornerStrategy(ParamValues values)
      : ConfiguredStrategy(kName, param_specs(), std::move(values)),
        preference_(value("preference")),
        speed_weight_(value("speed_weight")) {
    const double x = kTable.half_width() - value("margin");
    const double deep = value("depth_fraction") * (kTable.half_length() - value("margin"));
    const double shallow = value("short_depth");
    if (!(shallow < deep)) {
      throw ParamError("params.short_depth",
                       "must be less than the deep corners' distance from the net, " +
                           std::to_string(deep) + " m (depth_fraction · (half length − margin))");
    }
    corners_ = {planner::Vec2(-x, deep), planner::Vec2(x, deep), planner::Vec2(-x, shallow),
                planner::Vec2(x, shallow)};
  }

  // Index into corners() of the corner farthest from `opponent` in the table's plane (ties: the
  // lowest index).
  std::size_t farthest(const physics::Vec3& opponent) const {
    const planner::Vec2 o(opponent.x(), opponent.y());
    std::size_t best = 0;
    double best_d = -1.0;
    for (std::size_t i = 0; i < corners_.size(); ++i) {
      const double d = (corners_[i] - o).squaredNorm();
      if (d > best_d) {
        best_d = d;
        best = i;
      }
    }
    return best;
  }

  // Always two draws (whichever corner wins), so the generator advances the same every time.
  ShotIntent choose(const RallyContext& context, Rng& rng) const override {
    const double u_prefer = rng.uniform01();
    const double u_other = rng.uniform01();
    const std::size_t far = farthest(context.opponent_position);
    std::size_t pick = far;
    if (u_prefer >= preference_) {
      auto k = static_cast<std::size_t>(u_other * 3.0);  // 0, 1 or 2
      if (k > 2) k = 2;
      pick = k < far ? k : k + 1;  // one of the other three
    }
    ShotIntent intent;
    intent.target = corners_[pick];
    if (speed_weight_ > 0.0) {
      intent.objectives.push_back({planner::Quantity::kLandingSpeed, planner::Goal::kMax,
                                   speed_weight_});
    }
    return intent;
  }

 private:
  double preference_, speed_weight_;
  std::array<planner::Vec2, 4> corners_;
};

}  // namespace

void register_corner(Registry& registry) {
  registry.add(std::string(kName),
               "the four corners of the opponent's half, preferring the one farthest from the "
               "opponent",
               param_specs(), [](const ParamValues& v) -> std::unique_ptr<Strategy> {
                 return std::make_unique<CornerStrategy>(v);
               });
}

}  // namespace pingpong::strategies::detail
