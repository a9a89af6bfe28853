// `random`: a target uniform over the opponent's half, within a margin of the side and end
// lines and `net_margin` from the net.
#include <memory>

#include "strategies/builtin.hpp"

namespace pingpong::strategies::detail {

namespace {

constexpr std::string_view kName = "random";

const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> specs{
      {"margin", "distance of the targets from the side lines and the end line", 0.1, 0.0, 0.5,
       "m"},
      {"net_margin", "distance of the targets from the net", 0.25, 0.0, 1.0, "m"},
      {"landing_speed_weight", "weight of a `max landing_speed` term (0: no term)", 0.0, 0.0,
       100.0, "-"},
  };
  return specs;
}

class RandomStrategy final : public ConfiguredStrategy {
 public:
  explicit RandomStrategy(ParamValues values)
      : ConfiguredStrategy(kName, param_specs(), std::move(values)),
        half_x_(kTable.half_width() - value("margin")),
        y_min_(value("net_margin")),
        y_max_(kTable.half_length() - value("margin")),
        speed_weight_(value("landing_speed_weight")) {
    if (!(y_min_ < y_max_)) {
      throw ParamError("params.net_margin",
                       "leaves no room: net_margin + margin must be less than the half length " +
                           std::to_string(kTable.half_length()) + " m");
    }
  }

  // Two draws: x, then y.
  ShotIntent choose(const RallyContext& /*context*/, Rng& rng) const override {
    ShotIntent intent;
    const double x = rng.uniform(-half_x_, half_x_);
    const double y = rng.uniform(y_min_, y_max_);
    intent.target = planner::Vec2(x, y);
    if (speed_weight_ > 0.0) {
      intent.objectives.push_back({planner::Quantity::kLandingSpeed, planner::Goal::kMax,
                                   speed_weight_});
    }
    return intent;
  }

 private:
  double half_x_, y_min_, y_max_, speed_weight_;
};

}  // namespace

void register_random(Registry& registry) {
  registry.add(std::string(kName), "a target uniform over the opponent's half, within margins",
               param_specs(), [](const ParamValues& v) -> std::unique_ptr<Strategy> {
                 return std::make_unique<RandomStrategy>(v);
               });
}

}  // namespace pingpong::strategies::detail
