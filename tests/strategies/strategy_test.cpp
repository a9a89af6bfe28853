// strategies/: each strategy's choices, the registry's validation, determinism, coach terms.
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "strategies/registry.hpp"
#include "strategies/strategy.hpp"

namespace pingpong::strategies {
namespace {

using nlohmann::json;
using planner::Goal;
using planner::Objective;
using planner::Quantity;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

const physics::TableParams kTable{};
constexpr int kDraws = 20000;

Registry& reg() { return Registry::global(); }

// Runs `fn` and returns the ParamError it throws (fails the test when none is thrown).
template <typename Fn>
ParamError param_error(Fn fn) {
  try {
    fn();
  } catch (const ParamError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParamError thrown";
  return ParamError("", "");
}

RallyContext context_with_opponent(double x, double y) {
  RallyContext c;
  c.incoming.position = physics::Vec3(0.0, 1.5, 0.2);
  c.incoming.velocity = physics::Vec3(0.0, -5.0, 0.0);
  c.opponent_position = physics::Vec3(x, y, 0.0);
  return c;
}

TEST(Registry, ListsTheThreeBuiltIns) {
  EXPECT_THAT(reg().names(), ElementsAre("corner", "random", "spin-heavy"));
  for (const std::string& name : reg().names()) {
    EXPECT_FALSE(reg().description(name).empty());
    EXPECT_FALSE(reg().schema(name).empty());
    EXPECT_EQ(reg().create(name, json::object())->name(), name);
  }
}

TEST(Registry, DefaultsComeFromTheSchema) {
  for (const std::string& name : reg().names()) {
    const auto strategy = reg().create(name, json::object());
    const json p = strategy->params();
    ASSERT_EQ(p.size(), strategy->schema().size()) << name;
    for (const ParamSpec& spec : strategy->schema()) {
      ASSERT_TRUE(p.contains(spec.name)) << name << "." << spec.name;
      EXPECT_EQ(p[spec.name].get<double>(), spec.default_value) << name << "." << spec.name;
      EXPECT_GE(spec.default_value, spec.min);
      EXPECT_LE(spec.default_value, spec.max);
      EXPECT_FALSE(spec.unit.empty());
      EXPECT_FALSE(spec.description.empty());
    }
    // null counts as no parameters.
    EXPECT_EQ(reg().create(name, json())->params(), p);
  }
  const auto& random = reg().schema("random");
  EXPECT_EQ(random[0].name, "margin");
  EXPECT_EQ(random[0].default_value, 0.1);
  EXPECT_EQ(reg().create("corner", json::object())->params()["preference"].get<double>(), 0.8);
  EXPECT_EQ(reg().create("spin-heavy", json::object())->params()["depth"].get<double>(), 0.25);
}

TEST(Registry, GivenParametersAreKept) {
  const auto s = reg().create("random", json{{"margin", 0.2}, {"landing_speed_weight", 3}});
  EXPECT_EQ(s->params()["margin"].get<double>(), 0.2);
  EXPECT_EQ(s->params()["landing_speed_weight"].get<double>(), 3.0);
  EXPECT_EQ(s->params()["net_margin"].get<double>(), 0.25);
}

TEST(Registry, UnknownStrategy) {
  const ParamError e = param_error([] { (void)reg().create("lob", json::object()); });
  EXPECT_EQ(e.field(), "strategy");
  EXPECT_THAT(e.reason(), HasSubstr("lob"));
  EXPECT_THAT(e.reason(), HasSubstr("corner, random, spin-heavy"));
  EXPECT_EQ(param_error([] { (void)reg().schema("lob"); }).field(), "strategy");
}

TEST(Registry, UnknownParameter) {
  const ParamError e = param_error([] { (void)reg().create("random", json{{"margn", 0.1}}); });
  EXPECT_EQ(e.field(), "params.margn");
  EXPECT_THAT(e.reason(), HasSubstr("unknown"));
  EXPECT_THAT(e.reason(), HasSubstr("margin"));  // lists the known ones
  EXPECT_EQ(std::string(e.what()), "params.margn: " + e.reason());
}

TEST(Registry, OutOfRange) {
  const ParamError e = param_error([] { (void)reg().create("corner", json{{"preference", 1.5}}); });
  EXPECT_EQ(e.field(), "params.preference");
  EXPECT_THAT(e.reason(), HasSubstr("[0, 1]"));
  EXPECT_THAT(e.reason(), HasSubstr("1.5"));
  EXPECT_EQ(param_error([] { (void)reg().create("random", json{{"margin", -0.01}}); }).field(),
            "params.margin");
  EXPECT_THAT(param_error([] { (void)reg().create("random", json{{"margin", 0.6}}); }).reason(),
              HasSubstr("m,"));  // the unit
  EXPECT_EQ(param_error([] { (void)reg().create("spin-heavy", json{{"spin_weight", 0}}); }).field(),
            "params.spin_weight");
}

TEST(Registry, NotANumber) {
  for (const json& bad : {json("0.1"), json(true), json::array({0.1}), json(nullptr),
                          json::object()}) {
    const ParamError e = param_error([&] { (void)reg().create("random", json{{"margin", bad}}); });
    EXPECT_EQ(e.field(), "params.margin") << bad.dump();
    EXPECT_THAT(e.reason(), HasSubstr("number")) << bad.dump();
  }
  // Not finite (a JSON document cannot hold one, but a json value built in C++ can).
  const ParamError e = param_error([] {
    (void)reg().create("random", json{{"margin", std::numeric_limits<double>::quiet_NaN()}});
  });
  EXPECT_EQ(e.field(), "params.margin");
  EXPECT_THAT(e.reason(), HasSubstr("finite"));
}

TEST(Registry, ParamsMustBeAnObject) {
  const ParamError e = param_error([] { (void)reg().create("random", json::array()); });
  EXPECT_EQ(e.field(), "params");
  EXPECT_EQ(param_error([] { (void)reg().create("random", json(3)); }).field(), "params");
}

TEST(Registry, ConstraintsAcrossParameters) {
  EXPECT_EQ(param_error([] {
              (void)reg().create("random", json{{"margin", 0.5}, {"net_margin", 1.0}});
            }).field(),
            "params.net_margin");
  EXPECT_EQ(param_error([] {
              (void)reg().create("corner", json{{"depth_fraction", 0.3}, {"short_depth", 0.6}});
            }).field(),
            "params.short_depth");
  EXPECT_EQ(param_error([] {
              (void)reg().create("spin-heavy", json{{"spin_weight", 1}, {"clearance_weight", 2}});
            }).field(),
            "params.clearance_weight");
}

TEST(Registry, AddingAStrategyIsOneRegistration) {
  class Fixed final : public Strategy {
   public:
    explicit Fixed(double y) : y_(y) {}
    std::string_view name() const override { return "fixed"; }
    const std::vector<ParamSpec>& schema() const override {
      static const std::vector<ParamSpec> s{{"y", "target y", 1.0, 0.1, 1.3, "m"}};
      return s;
    }
    nlohmann::json params() const override { return {{"y", y_}}; }
    ShotIntent choose(const RallyContext&, Rng&) const override {
      return {planner::Vec2(0.0, y_), {}};
    }

   private:
    double y_;
  };
  Registry r;
  r.add("fixed", "always the same point", {{"y", "target y", 1.0, 0.1, 1.3, "m"}},
        [](const ParamValues& v) { return std::make_unique<Fixed>(v.get("y")); });
  EXPECT_THAT(r.names(), ElementsAre("fixed"));
  Rng rng(1);
  EXPECT_EQ(r.create("fixed", json{{"y", 0.5}})->choose({}, rng).target.y(), 0.5);
  EXPECT_THROW(r.add("fixed", "again", {}, [](const ParamValues&) { return nullptr; }),
               std::invalid_argument);
  EXPECT_THROW(r.add("bad", "default out of range", {{"y", "", 2.0, 0.0, 1.0, "m"}},
                     [](const ParamValues&) { return nullptr; }),
               std::invalid_argument);
}

TEST(RandomStrategy, UniformOverTheHalfWithinTheMargins) {
  for (const json& params : {json::object(), json{{"margin", 0.3}, {"net_margin", 0.5}}}) {
    const auto s = reg().create("random", params);
    const double margin = s->params()["margin"].get<double>();
    const double net_margin = s->params()["net_margin"].get<double>();
    const double x_max = kTable.half_width() - margin;
    const double y_max = kTable.half_length() - margin;
    Rng rng(7);
    double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9, sum_x = 0.0, sum_y = 0.0;
    for (int i = 0; i < kDraws; ++i) {
      const ShotIntent intent = s->choose(context_with_opponent(0.0, 2.0), rng);
      const planner::Vec2& t = intent.target;
      ASSERT_GE(t.x(), -x_max);
      ASSERT_LE(t.x(), x_max);
      ASSERT_GE(t.y(), net_margin);
      ASSERT_LE(t.y(), y_max);
      ASSERT_TRUE(kTable.on_opponent_half(t.x(), t.y()));
      EXPECT_TRUE(intent.objectives.empty());  // landing_speed_weight 0: no term
      min_x = std::min(min_x, t.x());
      max_x = std::max(max_x, t.x());
      min_y = std::min(min_y, t.y());
      max_y = std::max(max_y, t.y());
      sum_x += t.x();
      sum_y += t.y();
    }
    // Covers the whole rectangle, centred on it.
    EXPECT_NEAR(min_x, -x_max, 0.01);
    EXPECT_NEAR(max_x, x_max, 0.01);
    EXPECT_NEAR(min_y, net_margin, 0.01);
    EXPECT_NEAR(max_y, y_max, 0.01);
    EXPECT_NEAR(sum_x / kDraws, 0.0, 0.02);
    EXPECT_NEAR(sum_y / kDraws, 0.5 * (net_margin + y_max), 0.02);
  }
}

TEST(RandomStrategy, LandingSpeedTerm) {
  const auto s = reg().create("random", json{{"landing_speed_weight", 0.5}});
  Rng rng(1);
  const ShotIntent intent = s->choose({}, rng);
  ASSERT_EQ(intent.objectives.size(), 1u);
  EXPECT_EQ(intent.objectives[0].quantity, Quantity::kLandingSpeed);
  EXPECT_EQ(intent.objectives[0].goal, Goal::kMax);
  EXPECT_EQ(intent.objectives[0].weight, 0.5);
}

TEST(CornerStrategy, PicksTheCornersWithinTheMargin) {
  const auto s = reg().create("corner", json{{"margin", 0.2}, {"short_depth", 0.4},
                                             {"depth_fraction", 0.9}});
  const double x = kTable.half_width() - 0.2;
  const double deep = 0.9 * (kTable.half_length() - 0.2);
  std::set<std::pair<double, double>> seen;
  Rng rng(3);
  for (int i = 0; i < 2000; ++i) {
    const planner::Vec2 t = s->choose(context_with_opponent(0.0, 2.0), rng).target;
    EXPECT_DOUBLE_EQ(std::abs(t.x()), x);
    EXPECT_TRUE(t.y() == deep || t.y() == 0.4) << t.y();
    seen.insert({t.x(), t.y()});
  }
  EXPECT_EQ(seen.size(), 4u);  // every corner comes up
}

TEST(CornerStrategy, PrefersTheFarthestCornerFromTheOpponent) {
  struct Case {
    double ox, oy;
    double expect_x_sign;
    bool expect_deep;
  };
  const double preference = 0.8;
  const auto s = reg().create("corner", json::object());
  // Standing far behind the end line on the right, the farthest corner is the short left one;
  // standing at the net on the left (far-fetched, but it shows the geometry), the deep right one.
  for (const Case& c : {Case{0.5, 2.2, -1.0, false}, Case{-0.6, 0.1, 1.0, true},
                        Case{-0.4, 2.0, 1.0, false}}) {
    Rng rng(11);
    int farthest = 0;
    for (int i = 0; i < kDraws; ++i) {
      const planner::Vec2 t = s->choose(context_with_opponent(c.ox, c.oy), rng).target;
      const bool deep = t.y() > 0.5;
      if (t.x() * c.expect_x_sign > 0.0 && deep == c.expect_deep) ++farthest;
    }
    // Binomial: σ = √(0.8·0.2/20000) ≈ 0.003.
    EXPECT_NEAR(static_cast<double>(farthest) / kDraws, preference, 0.015)
        << "opponent at " << c.ox << ", " << c.oy;
  }
  // preference 1: always the farthest; 0: never.
  for (const double p : {0.0, 1.0}) {
    const auto sp = reg().create("corner", json{{"preference", p}});
    Rng rng(5);
    for (int i = 0; i < 500; ++i) {
      const planner::Vec2 t = sp->choose(context_with_opponent(0.5, 2.2), rng).target;
      const bool is_farthest = t.x() < 0.0 && t.y() < 0.5;
      EXPECT_EQ(is_farthest, p == 1.0);
    }
  }
}

TEST(CornerStrategy, SpeedTerm) {
  Rng rng(1);
  EXPECT_TRUE(reg().create("corner", json::object())->choose({}, rng).objectives.empty());
  const ShotIntent intent =
      reg().create("corner", json{{"speed_weight", 2.0}})->choose({}, rng);
  ASSERT_EQ(intent.objectives.size(), 1u);
  EXPECT_EQ(intent.objectives[0].quantity, Quantity::kLandingSpeed);
  EXPECT_EQ(intent.objectives[0].weight, 2.0);
}

TEST(SpinHeavyStrategy, DeepTargetsAndADominantSpinTerm) {
  for (const json& params :
       {json::object(), json{{"depth", 0.1}, {"margin", 0.3}, {"spin_weight", 4},
                             {"clearance_weight", 1}}}) {
    const auto s = reg().create("spin-heavy", params);
    const json p = s->params();
    const double y = kTable.half_length() - p["depth"].get<double>();
    const double x_max = kTable.half_width() - p["margin"].get<double>();
    Rng rng(9);
    double min_x = 1e9, max_x = -1e9;
    for (int i = 0; i < kDraws; ++i) {
      const ShotIntent intent = s->choose(context_with_opponent(0.0, 2.0), rng);
      ASSERT_DOUBLE_EQ(intent.target.y(), y);
      ASSERT_GE(intent.target.x(), -x_max);
      ASSERT_LE(intent.target.x(), x_max);
      min_x = std::min(min_x, intent.target.x());
      max_x = std::max(max_x, intent.target.x());
      ASSERT_FALSE(intent.objectives.empty());
      EXPECT_EQ(intent.objectives[0].quantity, Quantity::kSpin);
      EXPECT_EQ(intent.objectives[0].goal, Goal::kMax);
      EXPECT_EQ(intent.objectives[0].weight, p["spin_weight"].get<double>());
      for (std::size_t k = 1; k < intent.objectives.size(); ++k) {
        EXPECT_LE(intent.objectives[k].weight, intent.objectives[0].weight);
      }
    }
    EXPECT_GT(y, 0.5 * kTable.half_length());  // deep: in the far half of the opponent's half
    EXPECT_NEAR(min_x, -x_max, 0.01);
    EXPECT_NEAR(max_x, x_max, 0.01);
  }
  EXPECT_EQ(reg().create("spin-heavy", json::object())->params()["spin_weight"].get<double>(), 1.0);
}

TEST(Strategies, DeterministicBySeed) {
  for (const std::string& name : reg().names()) {
    const auto a = reg().create(name, json::object());
    const auto b = reg().create(name, json::object());
    Rng r1(42), r2(42), r3(43);
    bool differs = false;
    for (int i = 0; i < 200; ++i) {
      const RallyContext c = context_with_opponent(0.3 * std::sin(i), 2.0);
      const ShotIntent x = a->choose(c, r1);
      const ShotIntent y = b->choose(c, r2);
      const ShotIntent z = a->choose(c, r3);
      ASSERT_EQ(x.target.x(), y.target.x()) << name;
      ASSERT_EQ(x.target.y(), y.target.y()) << name;
      ASSERT_EQ(x.objectives.size(), y.objectives.size());
      if (x.target != z.target) differs = true;
    }
    EXPECT_TRUE(differs) << name << ": another seed should give other choices";
    EXPECT_EQ(r1.next_u64(), r2.next_u64());  // the generators advanced alike
  }
}

TEST(CoachObjectives, LayeredOnTheStrategy) {
  Rng rng(1);
  const ShotIntent base = reg().create("spin-heavy", json::object())->choose({}, rng);
  const ShotIntent layered = with_coach_objectives(
      base, {{Quantity::kSensitivity, Goal::kMin, 2.0}, {Quantity::kSpin, Goal::kMax, 0.5},
             {Quantity::kSpin, Goal::kMin, 0.1}});
  EXPECT_EQ(layered.target, base.target);
  ASSERT_EQ(layered.objectives.size(), 3u);
  EXPECT_EQ(layered.objectives[0].quantity, Quantity::kSpin);  // merged into the strategy's
  EXPECT_EQ(layered.objectives[0].goal, Goal::kMax);
  EXPECT_DOUBLE_EQ(layered.objectives[0].weight, 1.5);
  EXPECT_EQ(layered.objectives[1].quantity, Quantity::kSensitivity);
  EXPECT_EQ(layered.objectives[1].weight, 2.0);
  EXPECT_EQ(layered.objectives[2].quantity, Quantity::kSpin);
  EXPECT_EQ(layered.objectives[2].goal, Goal::kMin);
  // No coach terms: unchanged.
  EXPECT_EQ(with_coach_objectives(base, {}).objectives.size(), base.objectives.size());
}

TEST(CoachObjectives, CappedAtTheLimit) {
  std::vector<Objective> coach;
  for (int q = 0; q <= static_cast<int>(planner::kLastQuantity); ++q) {
    for (const Goal g : {Goal::kMax, Goal::kMin}) {
      coach.push_back({static_cast<Quantity>(q), g, 0.1});
    }
  }
  ASSERT_GT(coach.size(), planner::kMaxObjectives);
  // Exactly at the limit: fine.
  const std::vector<Objective> at_limit(coach.begin(),
                                        coach.begin() + std::ptrdiff_t{planner::kMaxObjectives});
  EXPECT_EQ(with_coach_objectives({}, at_limit).objectives.size(), planner::kMaxObjectives);
  // One more: an error naming the field and the limit.
  const std::vector<Objective> over(coach.begin(),
                                    coach.begin() + std::ptrdiff_t{planner::kMaxObjectives + 1});
  const ParamError e = param_error([&] { (void)with_coach_objectives({}, over); });
  EXPECT_EQ(e.field(), "coach_objectives");
  EXPECT_THAT(e.reason(), HasSubstr("16"));
  // The strategy's own terms count: spin-heavy's spin term plus 16 distinct coach terms.
  Rng rng(1);
  const ShotIntent spin = reg().create("spin-heavy", json::object())->choose({}, rng);
  std::vector<Objective> sixteen_without_max_spin;
  for (const Objective& o : coach) {
    if (!(o.quantity == Quantity::kSpin && o.goal == Goal::kMax) &&
        sixteen_without_max_spin.size() < planner::kMaxObjectives) {
      sixteen_without_max_spin.push_back(o);
    }
  }
  EXPECT_EQ(param_error([&] { (void)with_coach_objectives(spin, sixteen_without_max_spin); })
                .field(),
            "coach_objectives");
}

TEST(CoachObjectives, BadWeights) {
  for (const double w : {-1.0, std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN()}) {
    const ParamError e = param_error([&] {
      (void)with_coach_objectives({}, {{Quantity::kSpin, Goal::kMax, 1.0},
                                       {Quantity::kFlightTime, Goal::kMin, w}});
    });
    EXPECT_EQ(e.field(), "coach_objectives[1].weight");
  }
}

}  // namespace
}  // namespace pingpong::strategies
