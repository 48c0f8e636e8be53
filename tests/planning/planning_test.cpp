// Subgoal refinement's optimisers (the seed's §5.4, App. C.3): the rule-set
// algebra on the seed's own worked examples, the analytic minimum against
// dense sampling of a learned tree, and a two-action refinement whose
// optimum is known in closed form, found by all three optimisers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "midsize/models/dataset.hpp"
#include "midsize/planning/optimize.hpp"
#include "midsize/planning/rule_set.hpp"
#include "midsize/planning/sequence.hpp"

namespace mp = midsize::planning;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

mp::AffineRule rule(mp::Interval a, mp::Interval b, double ca, double cb, double c) {
  return {{a, b}, {ca, cb}, c};
}
mp::Interval at_most(double hi) { return {-kInf, hi}; }
mp::Interval above(double lo) { return {lo, kInf}; }
mp::Interval between(double lo, double hi) { return {lo, hi}; }
const mp::Interval any{};

/// The seed's C.3.3 example: a two-action sum t1(a) + t2(a) whose optimum is
/// known in closed form: t1 = |a| + 2 (best at 0), t2 = 2 |a − 1| + 3 (best
/// at 1): the sum is lowest at a = 1, 6 s.
double t1(double a) { return std::abs(a) + 2; }
double t2(double a) { return 2 * std::abs(a - 1) + 3; }

}  // namespace

TEST(RuleSet, TheSeedsSingleTreeExampleHasItsMinimumAtACorner) {
  // App. C.3.1: R1 … R4 over dist in [0, 3] and angle in [0, π]
  const mp::RuleSet tree({"dist", "angle"},
                         {rule(at_most(0.59), any, 1.39, 0.68, 0.09),
                          rule(between(0.59, 1.52), at_most(0.62), 1.35, 0.22, 0.13),
                          rule(between(0.59, 1.52), above(0.62), -0.01, 0.80, 1.15),
                          rule(above(1.52), any, 1.32, 0.51, 0.15)});
  const auto m = tree.minimize({{0.0, 3.0}, {0.0, std::numbers::pi}});
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->value, 0.09, 1e-12);
  EXPECT_EQ(m->rule, 0u);
  EXPECT_EQ(m->x, (std::vector<double>{0.0, 0.0}));
  // C.3.2: a bound variable is a range of one value; R2 drops out
  const auto bound = tree.minimize({{0.0, 3.0}, {0.7, 0.7}});
  ASSERT_TRUE(bound);
  EXPECT_NEAR(bound->value, 1.39 * 0 + 0.68 * 0.7 + 0.09, 1e-12);  // 0.566: the seed's 0.57
  // R3 alone: its corner is dist 1.52 (falling), angle 0.62 (its open low end,
  // taken a hair inside, where R3 holds): 1.63
  const mp::RuleSet r3({"dist", "angle"}, {tree.rules()[2]});
  const auto at_r3 = r3.minimize({{0.0, 3.0}, {0.0, std::numbers::pi}});
  EXPECT_NEAR(at_r3->value, -0.01 * 1.52 + 0.80 * 0.62 + 1.15, 1e-8);
  EXPECT_GT(at_r3->x[1], 0.62);
  EXPECT_EQ(r3.rule_for(at_r3->x), std::optional<std::size_t>(0));
  // no rule's box meets a range outside them all
  EXPECT_FALSE(mp::RuleSet({"dist", "angle"}, {tree.rules()[0]}).minimize({{1.0, 2.0}, {0.0, 1.0}}));
}

TEST(RuleSet, MergingTheSeedsTwoTreesGivesItsSixRules) {
  // App. C.3.3: RuleSet 1 (lm1 … lm3) and RuleSet 2 (lm4 … lm6) over a and b
  const mp::RuleSet one({"a", "b"}, {rule(at_most(1), at_most(3), 3, 2, 1), rule(at_most(1), above(3), 4, 5, 6),
                                     rule(above(1), any, 3, 4, 1)});
  const mp::RuleSet two({"a", "b"}, {rule(any, at_most(2), 1, 1, 1), rule(at_most(2), above(2), 1, 3, 2),
                                     rule(above(2), above(2), 1, 2, 3)});
  const auto merged = mp::RuleSet::merge(one, two);
  ASSERT_TRUE(merged) << merged.error().message();
  // nine pairs, three contradictory (lm1+lm6, lm2+lm4, lm2+lm6): the seed's six, in its order
  struct Expected {
    double a_lo, a_hi, b_lo, b_hi, ca, cb, c;
  };
  const std::vector<Expected> six = {{-kInf, 1, -kInf, 2, 4, 3, 2}, {-kInf, 1, 2, 3, 4, 5, 3},
                                     {-kInf, 1, 3, kInf, 5, 8, 8},  {1, kInf, -kInf, 2, 4, 5, 2},
                                     {1, 2, 2, kInf, 4, 7, 3},      {2, kInf, 2, kInf, 4, 6, 4}};
  ASSERT_EQ(merged->rules().size(), six.size());
  for (std::size_t k = 0; k < six.size(); ++k) {
    const mp::AffineRule& r = merged->rules()[k];
    SCOPED_TRACE(k);
    EXPECT_EQ(r.box[0].lo, six[k].a_lo);
    EXPECT_EQ(r.box[0].hi, six[k].a_hi);
    EXPECT_EQ(r.box[1].lo, six[k].b_lo);
    EXPECT_EQ(r.box[1].hi, six[k].b_hi);
    EXPECT_EQ(r.coefficients, (std::vector<double>{six[k].ca, six[k].cb}));
    EXPECT_EQ(r.intercept, six[k].c);
  }
  // and everywhere the merged set is the sum of the two
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 5.0);
  for (int i = 0; i < 1000; ++i) {
    const std::vector<double> x = {u(rng), u(rng)};
    ASSERT_NEAR(*merged->value(x), *one.value(x) + *two.value(x), 1e-9) << x[0] << ", " << x[1];
  }
  EXPECT_FALSE(mp::RuleSet::merge(one, mp::RuleSet({"a", "c"}, {}))) << "other variables";
}

TEST(RuleSet, TheAnalyticMinimumOfALearnedTreeIsNoWorseThanDenseSampling) {
  // a model tree learned on a bumpy function of two variables
  midsize::models::Dataset data;
  data.features = {"u", "v"};
  data.target = "t";
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 4.0);
  for (int i = 0; i < 3000; ++i) {
    const double x = u(rng), y = u(rng);
    data.add(std::vector<double>{x, y}, 3 + std::abs(x - 1.3) * 1.5 + std::abs(y - 2.6) + 0.3 * std::sin(3 * x));
  }
  const auto tree = midsize::models::ModelTree::train(data);
  ASSERT_GT(tree.leaves(), 3u);
  const mp::RuleSet rules = mp::RuleSet::from_model_tree(tree);
  ASSERT_EQ(rules.rules().size(), tree.leaves());
  const auto m = rules.minimize({{0.0, 4.0}, {0.0, 4.0}});
  ASSERT_TRUE(m);
  double sampled = kInf;
  for (int i = 0; i <= 400; ++i)
    for (int j = 0; j <= 400; ++j) sampled = std::min(sampled, tree.predict(std::vector<double>{i * 0.01, j * 0.01}));
  EXPECT_LE(m->value, sampled + 1e-9) << "the corners hold the minimum";
  EXPECT_GT(m->value, sampled - 0.05) << "and it is the tree's, not lower";
  // the rule set predicts what the tree predicts
  for (int i = 0; i < 500; ++i) {
    const std::vector<double> x = {u(rng), u(rng)};
    ASSERT_NEAR(*rules.value(x), tree.predict(x), 1e-9);
  }
}

TEST(Refinement, ATwoActionSequenceWithAKnownOptimumIsFoundByEveryOptimiser) {
  // analytic: each action's time as rules over the shared free parameter a, merged
  const mp::RuleSet first({"a"}, {{{at_most(0)}, {-1}, 2}, {{above(0)}, {1}, 2}});
  const mp::RuleSet second({"a"}, {{{at_most(1)}, {-2}, 5}, {{above(1)}, {2}, 1}});
  const auto both = mp::RuleSet::merge(first, second);
  ASSERT_TRUE(both);
  const auto exact = both->minimize({{-3.0, 3.0}});
  ASSERT_TRUE(exact);
  // at a rule's own end the minimiser stands a hair (1e-9) inside it
  EXPECT_NEAR(exact->value, 6.0, 1e-8);
  EXPECT_NEAR(exact->x[0], 1.0, 1e-8);
  // the greedy choice (the first action alone) is a = 0: 7 s in all
  EXPECT_NEAR(first.minimize({{-3.0, 3.0}})->x[0], 0.0, 1e-8);
  EXPECT_DOUBLE_EQ(t1(0) + t2(0), 7.0);

  const mp::Objective sum = [](std::span<const double> x) -> std::optional<double> { return t1(x[0]) + t2(x[0]); };
  const auto ga = mp::genetic_minimize(sum, {{-3.0, 3.0}});
  ASSERT_TRUE(ga) << ga.error().message();
  EXPECT_TRUE(ga->found);
  EXPECT_NEAR(ga->x[0], 1.0, 1e-3);
  EXPECT_LE(ga->value, exact->value * 1.0001) << "within 0.01 % of the analytic optimum";
  EXPECT_GE(ga->value, exact->value) << "never below it";
  EXPECT_LE(ga->generations, 500);
  const auto sampled = mp::sample_minimize(sum, {{-3.0, 3.0}}, 1000, 1);
  ASSERT_TRUE(sampled);
  EXPECT_EQ(sampled->evaluations, 1000u);
  EXPECT_NEAR(sampled->value, 6.0, 0.05);
}

TEST(Refinement, TheGeneticAlgorithmIsDeterministicHonoursInvalidCandidatesAndScales) {
  const mp::Objective bowl = [](std::span<const double> x) -> std::optional<double> {
    if (x[0] < 0.5) return std::nullopt;  // invalid: e.g. an approach the models say fails
    double s = 0;
    for (std::size_t k = 0; k < x.size(); ++k) s += (x[k] - 0.1 * static_cast<double>(k)) * (x[k] - 0.1 * static_cast<double>(k));
    return s;
  };
  mp::GaOptions o;
  o.seed = 42;
  const auto a = mp::genetic_minimize(bowl, {{-1, 1}, {-1, 1}}, o), b = mp::genetic_minimize(bowl, {{-1, 1}, {-1, 1}}, o);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->x, b->x) << "the same seed, the same result, bit for bit";
  EXPECT_EQ(a->evaluations, b->evaluations);
  EXPECT_GE(a->x[0], 0.5) << "an invalid candidate never wins";
  EXPECT_NEAR(a->x[0], 0.5, 0.02);
  EXPECT_NEAR(a->x[1], 0.1, 0.02);
  o.seed = 43;
  EXPECT_NE(mp::genetic_minimize(bowl, {{-1, 1}, {-1, 1}}, o)->x, a->x);
  // eight free parameters (four way-points' heading and speed): near the optimum too
  std::vector<mp::Range> eight(8, mp::Range{-1, 1});
  const auto wide = mp::genetic_minimize(bowl, eight, o);
  ASSERT_TRUE(wide && wide->found);
  EXPECT_LT(wide->value, 0.25 + 0.05) << "the optimum is 0.25 (x0 at 0.5)";
  // a periodic parameter wraps: an optimum near +π is reached from the −π side too
  const mp::Objective across = [](std::span<const double> x) -> std::optional<double> {
    return std::abs(std::remainder(x[0] - 3.1, 2 * std::numbers::pi));
  };
  const auto wrapped = mp::genetic_minimize(across, {{-std::numbers::pi, std::numbers::pi, true}});
  ASSERT_TRUE(wrapped);
  EXPECT_LT(wrapped->value, 0.01);  // rad: the mutation step (a tenth of the range) bounds the precision
}

TEST(Refinement, BadRangesAreRefusedWithTheReason) {
  const mp::Objective any_time = [](std::span<const double>) -> std::optional<double> { return 1.0; };
  const auto none = mp::genetic_minimize(any_time, {});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message().find("no free parameter"), std::string::npos);
  const auto inverted = mp::genetic_minimize(any_time, {{0, 1}, {0.3, 0.1}});
  ASSERT_FALSE(inverted);
  EXPECT_NE(inverted.error().message().find("free parameter 1: its range is inverted"), std::string::npos)
      << inverted.error().message();
  EXPECT_FALSE(mp::sample_minimize(any_time, {{0, kInf}}, 10, 1));
  EXPECT_FALSE(mp::sample_minimize(any_time, {{0, 1}}, 0, 1));
  // nothing valid anywhere: said, not a made-up optimum
  const auto never = mp::genetic_minimize([](std::span<const double>) -> std::optional<double> { return std::nullopt; },
                                          {{0, 1}});
  ASSERT_TRUE(never);
  EXPECT_FALSE(never->found);
}

namespace {

/// approachBall then dribbleBall as in Fig. 5.8/5.10: the angle at the ball
/// is one free parameter (id 13) both actions take; the dribble also takes a
/// bound parameter (id 7, its distance to the destination, m).
mp::Sequence approach_then_dribble(bool with_rules) {
  mp::Sequence s;
  s.free[13] = {-3.0, 3.0};
  s.bound[7] = 2.0;
  mp::Step approach{"approachBall", {13}, [](std::span<const double> p) -> std::optional<double> { return t1(p[0]); }, {}};
  mp::Step dribble{"dribbleBall", {13, 7},
                   [](std::span<const double> p) -> std::optional<double> { return t2(p[0]) + p[1] - 2.0; }, {}};
  if (with_rules) {
    approach.rules = mp::RuleSet({"13"}, {{{at_most(0)}, {-1}, 2}, {{above(0)}, {1}, 2}});
    dribble.rules = mp::RuleSet({"13"}, {{{at_most(1)}, {-2}, 5}, {{above(1)}, {2}, 1}});
  }
  s.steps = {approach, dribble};
  return s;
}

}  // namespace

TEST(Sequence, RefinementChoosesTheSharedSubgoalForBothActionsGreedyOnlyForTheFirst) {
  const mp::Sequence s = approach_then_dribble(true);
  const auto refined = mp::refine(s, 2);
  ASSERT_TRUE(refined) << refined.error().message();
  EXPECT_EQ(refined->used, mp::Optimizer::kAnalytic);
  EXPECT_EQ(refined->merged_rules, 3u) << "four pairs, one contradictory (a <= 0 and a > 1)";
  EXPECT_NEAR(refined->values.at(13), 1.0, 1e-8);
  EXPECT_NEAR(refined->predicted_s, 6.0, 1e-8);
  ASSERT_EQ(refined->step_predicted_s.size(), 2u);
  EXPECT_NEAR(refined->step_predicted_s[0], 3.0, 1e-8);
  EXPECT_NEAR(refined->step_predicted_s[1], 3.0, 1e-8);
  // h = 1, greedy: the first action alone wants 0, which costs the sequence 7 s
  const auto greedy = mp::refine(s, 1);
  ASSERT_TRUE(greedy);
  EXPECT_NEAR(greedy->values.at(13), 0.0, 1e-8);
  EXPECT_NEAR(*mp::predicted_time(s, 2, greedy->values), 7.0, 1e-8);
  // the genetic algorithm and sampling find it too; without the dribble's
  // rule set the analytic minimiser is not exact, and the GA runs instead
  mp::RefineOptions ga;
  ga.optimizer = mp::Optimizer::kGenetic;
  EXPECT_NEAR(mp::refine(s, 2, ga)->values.at(13), 1.0, 1e-3);
  mp::RefineOptions sampling;
  sampling.optimizer = mp::Optimizer::kSampling;
  const auto sampled = mp::refine(s, 2, sampling);
  EXPECT_EQ(sampled->used, mp::Optimizer::kSampling);
  EXPECT_EQ(sampled->evaluations, 1000u);
  EXPECT_NEAR(sampled->predicted_s, 6.0, 0.05);
  const auto fallback = mp::refine(approach_then_dribble(false), 2);
  ASSERT_TRUE(fallback);
  EXPECT_EQ(fallback->used, mp::Optimizer::kGenetic);
  EXPECT_NEAR(fallback->values.at(13), 1.0, 1e-3);
}

TEST(Sequence, ALongerHorizonLooksFurtherAhead) {
  // three way-points in a row, each heading free; an action's time depends on
  // its goal heading and on how far the next heading turns from it
  mp::Sequence s;
  for (int k = 1; k <= 3; ++k) s.free[k] = {-1.0, 1.0};
  s.bound[0] = 0.0;  // the start heading
  const double wanted[3] = {0.8, -0.8, 0.8};
  for (int k = 0; k < 3; ++k) {
    const double w = wanted[k];
    s.steps.push_back({"goToPose", {k, k + 1}, [w](std::span<const double> p) -> std::optional<double> {
                         return 1.0 + std::abs(p[1] - w) + 0.8 * std::abs(p[1] - p[0]);
                       }, {}});
  }
  mp::RefineOptions o;
  o.optimizer = mp::Optimizer::kGenetic;
  // receding horizon (Fig. 5.15): at each way-point refine the next h actions,
  // commit the next heading, go on from there
  auto executed = [&](int h) {
    std::map<int, double> committed;
    for (int i = 0; i < 3; ++i) {
      mp::Sequence rest;
      rest.bound = s.bound;
      for (const auto& [id, v] : committed) rest.bound[id] = v;
      for (int id = i + 1; id <= 3; ++id) rest.free[id] = s.free.at(id);
      rest.steps.assign(s.steps.begin() + i, s.steps.end());
      const auto r = mp::refine(rest, h, o);
      EXPECT_TRUE(r && r->found) << h;
      EXPECT_EQ(r->step_predicted_s.size(), static_cast<std::size_t>(std::min(h, 3 - i)));
      committed[i + 1] = r->values.at(i + 1);
    }
    return *mp::predicted_time(s, 3, committed);
  };
  const double h1 = executed(1), h2 = executed(2), h3 = executed(3);
  // greedy: every heading the wanted one, every turn paid in full: 3 + 0.8·(0.8 + 1.6 + 1.6)
  EXPECT_NEAR(h1, 6.2, 1e-2);
  EXPECT_LT(h2, h1 - 0.1) << "looking one action ahead saves time";
  EXPECT_LE(h3, h2 + 1e-2) << "the whole sequence at once is no worse";
}

TEST(Sequence, ABadSequenceIsRefusedWithTheReasonBeforeOptimising) {
  auto expect_refused = [](const mp::Sequence& s, int horizon, const std::string& reason) {
    const auto r = mp::refine(s, horizon);
    ASSERT_FALSE(r) << reason;
    EXPECT_NE(r.error().message().find(reason), std::string::npos) << r.error().message();
  };
  mp::Sequence s = approach_then_dribble(true);
  expect_refused(s, 0, "the horizon must be at least 1, not 0");
  mp::Sequence unbound = s;
  unbound.bound.clear();
  expect_refused(unbound, 2, "action 2 (dribbleBall): parameter 7 is neither bound nor free");
  mp::Sequence both = s;
  both.bound[13] = 0.5;
  expect_refused(both, 2, "parameter 13 is both bound and free");
  mp::Sequence inverted = s;
  inverted.free[13] = {1.0, -1.0};
  expect_refused(inverted, 2, "parameter 13: its range is inverted");
  mp::Sequence no_model = s;
  no_model.steps[1].predict = nullptr;
  expect_refused(no_model, 2, "action 2 (dribbleBall) has no model");
  mp::Sequence other_rules = s;
  other_rules.steps[0].rules = mp::RuleSet({"x"}, {});
  expect_refused(other_rules, 2, "its rule set is not over the sequence's free parameters");
  // no valid choice anywhere: said, and nothing chosen
  mp::Sequence failing = approach_then_dribble(false);
  failing.steps[1].predict = [](std::span<const double>) -> std::optional<double> { return std::nullopt; };
  const auto none = mp::refine(failing, 2);
  ASSERT_TRUE(none);
  EXPECT_FALSE(none->found);
}

// App. C.3.4: a feature is affine in one free variable on a box, or not.
TEST(ExactRules, AffineFeaturesAreReadOffAndCheckedAtEveryCorner) {
  const mp::FeatureFunction f = [](std::span<const double> x) {
    return std::vector<double>{3.0, 2 * x[0] + 1, std::abs(x[1])};
  };
  const auto a = mp::affine_features(f, {{0.0, 1.0}, {1.0, 2.0}});
  ASSERT_TRUE(a);
  EXPECT_EQ((*a)[0].variable, -1);
  EXPECT_DOUBLE_EQ((*a)[0].constant, 3.0);
  EXPECT_EQ((*a)[1].variable, 0);
  EXPECT_DOUBLE_EQ((*a)[1].slope, 2.0);
  EXPECT_DOUBLE_EQ((*a)[1].constant, 1.0);
  EXPECT_EQ((*a)[2].variable, 1);
  EXPECT_DOUBLE_EQ((*a)[2].slope, 1.0);
  EXPECT_NEAR((*a)[2].constant, 0.0, 1e-12);
  EXPECT_FALSE(mp::affine_features(f, {{0.0, 1.0}, {-1.0, 1.0}})) << "|x| across its kink is not affine";
  const mp::FeatureFunction both = [](std::span<const double> x) { return std::vector<double>{x[0] + x[1]}; };
  EXPECT_FALSE(mp::affine_features(both, {{0.0, 1.0}, {0.0, 1.0}})) << "a feature of two variables";
}

// App. C.3.2 by hand: rules over features f0 = 1 + 2x and f1 = 3 become
// rules over x in [0, 2]: "f0 <= 2: 1 + f0" is x <= 0.5: 2 + 2x; "f0 > 2:
// 5 - f1" is x > 0.5: 2; "f1 > 4: ..." never holds and is dropped.
TEST(ExactRules, RulesOverFeaturesBecomeRulesOverTheFreeVariable) {
  const mp::RuleSet features({"f0", "f1"}, {{{at_most(2), any}, {1, 0}, 1},
                                            {{above(2), any}, {0, -1}, 5},
                                            {{any, above(4)}, {0, 0}, 0}});
  const mp::RuleSet x = mp::over_free_variables(
      features, {{0, 1.0, 2.0}, {-1, 3.0, 0.0}}, {"x"}, {{0.0, 2.0}});
  ASSERT_EQ(x.rules().size(), 2u);
  EXPECT_DOUBLE_EQ(x.rules()[0].box[0].lo, 0.0);
  EXPECT_TRUE(x.rules()[0].box[0].lo_closed);
  EXPECT_DOUBLE_EQ(x.rules()[0].box[0].hi, 0.5);
  EXPECT_DOUBLE_EQ(x.rules()[0].coefficients[0], 2.0);
  EXPECT_DOUBLE_EQ(x.rules()[0].intercept, 2.0);
  EXPECT_DOUBLE_EQ(x.rules()[1].box[0].lo, 0.5);
  EXPECT_FALSE(x.rules()[1].box[0].lo_closed);
  EXPECT_DOUBLE_EQ(x.rules()[1].box[0].hi, 2.0);
  EXPECT_DOUBLE_EQ(x.rules()[1].intercept, 2.0);
  EXPECT_DOUBLE_EQ(*x.value({0.25}), 2.5);
  EXPECT_DOUBLE_EQ(*x.value({1.5}), 2.0);
  // a falling feature turns the test round: f0 = 4 - 2x, "f0 <= 2" is x >= 1
  const mp::RuleSet falling = mp::over_free_variables(features, {{0, 4.0, -2.0}, {-1, 3.0, 0.0}}, {"x"}, {{0.0, 2.0}});
  ASSERT_EQ(falling.rules().size(), 2u);
  EXPECT_DOUBLE_EQ(falling.rules()[0].box[0].lo, 1.0);
  EXPECT_DOUBLE_EQ(falling.rules()[0].box[0].hi, 2.0);
  EXPECT_DOUBLE_EQ(falling.rules()[1].box[0].hi, 1.0);
}

// Splitting the range where an absolute value turns makes the tree exact:
// t = 2|x - 0.5| + 1 over [-1, 1] is lowest at 0.5 (1 s); without the split
// it is refused with the reason.
TEST(ExactRules, SplittingAtTheKinkMakesTheMinimumExactAndWithoutItItIsRefused) {
  const mp::RuleSet tree({"f"}, {{{any}, {2}, 1}});
  const mp::FeatureFunction f = [](std::span<const double> x) { return std::vector<double>{std::abs(x[0] - 0.5)}; };
  const auto split = mp::exact_rules(tree, f, {"x"}, {{-1.0, 1.0}}, {{0.5}});
  ASSERT_TRUE(split) << split.error().message();
  EXPECT_EQ(split->rules().size(), 2u);
  const auto m = split->minimize({{-1.0, 1.0}});
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->x[0], 0.5, 1e-8);
  EXPECT_NEAR(m->value, 1.0, 1e-8);
  for (double x = -1; x <= 1; x += 0.125) EXPECT_NEAR(*split->value({x}), 2 * std::abs(x - 0.5) + 1, 1e-12) << x;
  const auto unsplit = mp::exact_rules(tree, f, {"x"}, {{-1.0, 1.0}}, {{}});
  ASSERT_FALSE(unsplit);
  EXPECT_NE(unsplit.error().message().find("not affine"), std::string::npos) << unsplit.error().message();
}

// Where a formula jumps (an angle's wrap) the pieces are half-open: only one
// side's rules hold at the breakpoint, so two actions' rules from opposite
// sides are never merged into a value the models do not give there.
// f = x + 1 left of 0, x - 1 from 0 on: a jump of 2 at 0.
TEST(ExactRules, PiecesAreHalfOpenSoAJumpIsNeverMergedFromBothSides) {
  const mp::RuleSet tree({"f"}, {{{any}, {1}, 0}});
  const mp::FeatureFunction jump = [](std::span<const double> x) {
    return std::vector<double>{x[0] < 0 ? x[0] + 1 : x[0] - 1};
  };
  const auto rules = mp::exact_rules(tree, jump, {"x"}, {{-1.0, 1.0}}, {{0.0}});
  ASSERT_TRUE(rules) << rules.error().message();
  ASSERT_EQ(rules->rules().size(), 2u);
  EXPECT_TRUE(rules->rules()[0].box[0].hi_open) << "the left piece ends before 0";
  EXPECT_FALSE(rules->rules()[1].box[0].hi_open) << "the last piece keeps the range's end";
  EXPECT_DOUBLE_EQ(*rules->value({0.0}), -1.0) << "at 0 the right side's formula, as the feature gives";
  EXPECT_DOUBLE_EQ(*rules->value({-0.5}), 0.5);
  // the rule set against a mirror image of itself: merged, no rule of one side
  // meets one of the other at the breakpoint alone
  const auto both = mp::RuleSet::merge(*rules, *rules);
  ASSERT_TRUE(both);
  EXPECT_EQ(both->rules().size(), 2u) << "left with left, right with right";
  const auto m = both->minimize({{-1.0, 1.0}});
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->value, -2.0, 1e-8);
  EXPECT_NEAR(m->x[0], 0.0, 1e-8);
  EXPECT_NEAR(2 * jump(m->x)[0], m->value, 1e-8) << "the minimum is a value the features give";
}
