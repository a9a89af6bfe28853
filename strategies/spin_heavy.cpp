// `spin-heavy`: deep targets and a dominant `max spin` objective term.
#include <memory>

#include "strategies/builtin.hpp"

namespace pingpong::strategies::detail {

namespace {

constexpr std::string_view kName = "spin-heavy";

const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> specs{
      {"depth", "the targets' distance from the far end line", 0.25, 0.02, 0.8, "m"},
      {"margin", "distance of the targets from the side lines (x uniform between them)", 0.15,
       0.0, 0.5, "m"},
      {"spin_weight", "weight of the `max spin` term (|ω| of the struck ball)", 1.0, 0.001, 100.0,
       "-"},
      {"clearance_weight",
       "weight of a `max net_clearance` term (0: no term; at most spin_weight)", 0.0, 0.0, 100.0,
       "-"},
  };
  return specs;
}

class SpinHeavyStrategy final : public ConfiguredStrategy {
 public:
  explicit SpinHeavyStrategy(ParamValues values)
      : ConfiguredStrategy(kName, param_specs(), std::move(values)),
        half_x_(kTable.half_width() - value("margin")),
        y_(kTable.half_length() - value("depth")),
        spin_weight_(value("spin_weight")),
        clearance_weight_(value("clearance_weight")) {
    if (clearance_weight_ > spin_weight_) {
      throw ParamError("params.clearance_weight",
                       "must not exceed spin_weight: the spin term stays dominant");
    }
  }

  // One draw: x.
  ShotIntent choose(const RallyContext& /*context*/, Rng& rng) const override {
    ShotIntent intent;
    intent.target = planner::Vec2(rng.uniform(-half_x_, half_x_), y_);
    intent.objectives.push_back({planner::Quantity::kSpin, planner::Goal::kMax, spin_weight_});
    if (clearance_weight_ > 0.0) {
      intent.objectives.push_back({planner::Quantity::kNetClearance, planner::Goal::kMax,
                                   clearance_weight_});
    }
    return intent;
  }

 private:
  double half_x_, y_, spin_weight_, clearance_weight_;
};

}  // namespace

void register_spin_heavy(Registry& registry) {
  registry.add(std::string(kName), "deep targets with a dominant `max spin` objective term",
               param_specs(), [](const ParamValues& v) -> std::unique_ptr<Strategy> {
                 return std::make_unique<SpinHeavyStrategy>(v);
               });
}

}  // namespace pingpong::strategies::detail
