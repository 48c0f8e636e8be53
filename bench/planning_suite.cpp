// The planning suite: what subgoal refinement costs with the shipped AGILO
// models — the genetic algorithm over the approach's heading and speed at
// the ball (2 free parameters) and over four way-points (8), random
// sampling of 1000 candidates, and the analytic minimum: of the same
// approach-and-dribble problem (its goal at the ball, where the rules are
// exact: built, merged and minimised), and of the shipped goToPose tree
// merged with itself (its full size, the worst case).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "midsize/agents/action_models.hpp"
#include "midsize/models/model_tree.hpp"
#include "midsize/planning/optimize.hpp"
#include "midsize/planning/rule_set.hpp"
#include "suites.hpp"

namespace midsize::bench {
namespace {

models::ModelTree shipped(const std::string& name) {
  const std::string file = agents::shipped_model_file("agilo", name);
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  auto tree = models::ModelTree::from_json(text.str(), file);
  if (!tree) throw std::runtime_error(tree.error().message());
  return std::move(*tree);
}

template <typename F>
double ms(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

nlohmann::json run_planning_suite(const PlanningSuiteSettings& s) {
  const models::ModelTree go_to_pose = shipped("goToPose"), dribble = shipped("dribbleBall");
  // approachBall (goToPose onto the ball at heading φ_g, speed v_g) then dribbleBall to the destination
  const agents::RobotMotion robot{-3.0, 1.0, 0.0, 0.0, 0.0};
  const double ball_x = 0.0, ball_y = 0.0, dest_x = 3.0, dest_y = -1.5;
  const planning::Range heading{-std::numbers::pi, std::numbers::pi, true}, speed{0.0, 0.3};
  auto leg = [&](const agents::RobotMotion& from, double x, double y, double phi, double v) {
    return go_to_pose.predict(agents::go_to_pose_features(from, x, y, phi, v));
  };
  const planning::Objective approach_then_dribble = [&](std::span<const double> p) -> std::optional<double> {
    const agents::RobotMotion at_ball{ball_x, ball_y, p[0], p[1] * std::cos(p[0]), p[1] * std::sin(p[0])};
    return leg(robot, ball_x, ball_y, p[0], p[1]) +
           dribble.predict(agents::go_to_position_features(at_ball, dest_x, dest_y));
  };
  // four way-points, heading and speed free at each
  const double way[4][2] = {{-1.0, 2.0}, {1.5, 1.0}, {2.5, -1.5}, {0.0, -2.0}};
  const planning::Objective four_way_points = [&](std::span<const double> p) -> std::optional<double> {
    agents::RobotMotion at = robot;
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      const double phi = p[2 * k], v = p[2 * k + 1];
      sum += leg(at, way[k][0], way[k][1], phi, v);
      at = {way[k][0], way[k][1], phi, v * std::cos(phi), v * std::sin(phi)};
    }
    return sum;
  };
  // the same problem as exact rules over (φ, v): the ranges split where a feature's formula turns
  auto wrap = [](double a) { return std::remainder(a, 2 * std::numbers::pi); };
  const double pi = std::numbers::pi;
  const double to_ball = std::atan2(ball_y - robot.y_m, ball_x - robot.x_m), to_goal = std::atan2(dest_y - ball_y, dest_x - ball_x);
  const std::vector<double> breaks{wrap(to_ball + pi), wrap(robot.theta_rad), wrap(robot.theta_rad + pi), wrap(to_goal),
                                   wrap(to_goal + pi)};
  const planning::FeatureFunction approach_features = [&](std::span<const double> p) {
    return agents::go_to_pose_features(robot, ball_x, ball_y, p[0], p[1]);
  };
  const planning::FeatureFunction dribble_features = [&](std::span<const double> p) {
    const agents::RobotMotion at_ball{ball_x, ball_y, p[0], p[1] * std::cos(p[0]), p[1] * std::sin(p[0])};
    return agents::go_to_position_features(at_ball, dest_x, dest_y);
  };
  const std::vector<std::pair<double, double>> ranges{{-pi, pi}, {0.0, 0.3}};
  std::vector<double> ga2, ga8, sampled, analytic, self_merge, ga2_value, sampled_value, analytic_value;
  std::size_t merged_rules = 0, exact_merged_rules = 0;
  plan_runs(s.runs);
  for (int run = 0; run < s.runs; ++run) {
    const MeasuredRun measured;
    planning::GaOptions o;
    o.seed = static_cast<std::uint64_t>(run + 1);
    planning::Optimum best;
    ga2.push_back(ms([&] { best = *planning::genetic_minimize(approach_then_dribble, {heading, speed}, o); }));
    ga2_value.push_back(best.value);
    ga8.push_back(ms([&] {
      const auto eight = planning::genetic_minimize(four_way_points,
                                                    {heading, speed, heading, speed, heading, speed, heading, speed}, o);
      if (!eight) throw std::runtime_error(eight.error().message());
    }));
    sampled.push_back(ms([&] {
      best = *planning::sample_minimize(approach_then_dribble, {heading, speed}, 1000, o.seed);
    }));
    sampled_value.push_back(best.value);
    analytic.push_back(ms([&] {
      const auto a = planning::exact_rules(planning::RuleSet::from_model_tree(go_to_pose), approach_features, {"1", "2"},
                                           ranges, {breaks, {}});
      const auto d = planning::exact_rules(planning::RuleSet::from_model_tree(dribble), dribble_features, {"1", "2"},
                                           ranges, {breaks, {}});
      if (!a || !d) throw std::runtime_error("planning suite: the rules are not exact");
      const auto merged = planning::RuleSet::merge(*a, *d);
      exact_merged_rules = merged->rules().size();
      analytic_value.push_back(*approach_then_dribble(merged->minimize(ranges)->x));
    }));
    // the analytic minimiser at the shipped tree's size: two goToPose legs' rule sets merged
    // over its six features, minimised over their ranges
    self_merge.push_back(ms([&] {
      const planning::RuleSet rules = planning::RuleSet::from_model_tree(go_to_pose);
      const auto merged = planning::RuleSet::merge(rules, rules);
      merged_rules = merged->rules().size();
      merged->minimize({{0, 3}, {0, 12}, {0, std::numbers::pi}, {-std::numbers::pi, std::numbers::pi}, {0, 1},
                        {0, std::numbers::pi}});
    }));
  }
  return {{"suite", "planning"},
          {"runs", s.runs},
          {"tree_rules", go_to_pose.leaves()},
          {"merged_rules", merged_rules},
          {"exact_merged_rules", exact_merged_rules},
          {"refine_ga_ms", median(ga2)},
          {"refine_ga_8_params_ms", median(ga8)},
          {"refine_sampling_1000_ms", median(sampled)},
          {"refine_analytic_ms", median(analytic)},
          {"refine_analytic_self_merge_ms", median(self_merge)},
          {"analytic_predicted_s", median(analytic_value)},
          {"ga_predicted_s", median(ga2_value)},
          {"sampling_predicted_s", median(sampled_value)}};
}

}  // namespace midsize::bench
