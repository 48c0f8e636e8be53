#include "midsize/agents/refinement.hpp"

#include <cmath>
#include <numbers>

#include "detail/shipped.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/models/dataset.hpp"
#include "midsize/sim/match_loader.hpp"

namespace midsize::agents {
namespace {

constexpr double kPi = std::numbers::pi;

std::string listed(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// A model tree of `action` for `robot_type` with `features`, or why not.
Result<models::ModelTree> load_model(const std::string& file, const std::string& action,
                                     const std::string& robot_type, const std::vector<std::string>& features) {
  auto text = models::read_text_file(file);
  if (!text) return text.error();
  auto tree = models::ModelTree::from_json(*text, file);
  if (!tree) return tree.error();
  if (tree->features() != features)
    return Error{"not a " + action + " model: its features are (" + listed(tree->features()) + "), " + action +
                     "'s are (" + listed(features) + ")",
                 file};
  const auto& about = tree->about();
  if (const auto a = about.find("action"); a != about.end() && a->second != action)
    return Error{"a model of " + a->second + ", not of " + action, file};
  if (const auto r = about.find("robot"); r != about.end() && r->second != robot_type)
    return Error{"a model learned for robot type '" + r->second + "', not for '" + robot_type + "'", file};
  return std::move(*tree);
}

}  // namespace

Result<ApproachModels> ApproachModels::load(const std::string& models_dir, const std::string& robot_type) {
  const std::string stem = models_dir + "/" + robot_type + "_";
  auto approach = load_model(stem + "goToPose.json", "goToPose", robot_type, go_to_pose_feature_names());
  if (!approach) return approach.error();
  auto dribble = load_model(stem + "dribbleBall.json", "dribbleBall", robot_type, go_to_position_feature_names());
  if (!dribble) return dribble.error();
  return ApproachModels{std::move(*approach), std::move(*dribble)};
}

Result<std::shared_ptr<const ApproachModels>> ApproachModels::shipped(const std::string& robot_type) {
  const std::string dir = sim::default_config_dir() + "/models";
  return detail::shipped_once<ApproachModels>(dir + "/" + robot_type, [&] { return load(dir, robot_type); });
}

Eigen::Vector2d approach_point(const ApproachProblem& p, double heading_rad) {
  return p.ball - p.stand_off_m * Eigen::Vector2d(std::cos(heading_rad), std::sin(heading_rad));
}

planning::Sequence approach_then_dribble(const ApproachModels& models, const ApproachProblem& problem) {
  planning::Sequence q;
  q.free[kHeadingAtBallId] = {-kPi, kPi, true};
  q.free[kSpeedAtBallId] = {0.0, problem.max_speed_at_ball_mps};
  const ApproachModels* m = &models;
  q.steps.push_back({"goToPose", {kHeadingAtBallId, kSpeedAtBallId},
                     [m, problem](std::span<const double> p) -> std::optional<double> {
                       const Eigen::Vector2d at = approach_point(problem, p[0]);
                       return m->go_to_pose.predict(go_to_pose_features(problem.robot, at.x(), at.y(), p[0], p[1]));
                     },
                     {}});
  q.steps.push_back({"dribbleBall", {kHeadingAtBallId, kSpeedAtBallId},
                     [m, problem](std::span<const double> p) -> std::optional<double> {
                       const Eigen::Vector2d at = approach_point(problem, p[0]);
                       const RobotMotion arrived{at.x(), at.y(), p[0], p[1] * std::cos(p[0]), p[1] * std::sin(p[0])};
                       return m->dribble.predict(
                           go_to_position_features(arrived, problem.destination.x(), problem.destination.y()));
                     },
                     {}});
  return q;
}

ApproachPlanner::ApproachPlanner(std::shared_ptr<const ApproachModels> models, std::uint64_t seed,
                                 PlannerOptions options)
    : models_(std::move(models)), seed_(seed), options_(options) {}

ApproachChoice ApproachPlanner::choose(double now_s, const ApproachProblem& problem, double fixed_heading_rad,
                                       double fixed_speed_mps) {
  const bool stale = !plan_ || now_s - plan_->made_s >= options_.replan_s - 1e-9 ||
                     (problem.ball - plan_->ball).norm() > options_.ball_moved_m ||
                     (problem.destination - plan_->destination).norm() > options_.destination_moved_m;
  if (!stale) {
    ++counters_.reused;
    return plan_->choice;
  }
  const planning::Sequence q = approach_then_dribble(*models_, problem);
  auto predicted = [&](double heading, double speed) {
    return planning::predicted_time(q, 2, {{kHeadingAtBallId, heading}, {kSpeedAtBallId, speed}});
  };
  ApproachChoice fixed{fixed_heading_rad, fixed_speed_mps, 0, 0, false};
  const std::optional<double> fixed_s = predicted(fixed_heading_rad, fixed_speed_mps);
  fixed.predicted_s = fixed.fixed_predicted_s = fixed_s.value_or(0);

  planning::RefineOptions options;
  options.optimizer = planning::Optimizer::kGenetic;
  const bool warm = plan_ && plan_->choice.refined;
  options.ga = warm ? options_.replan : options_.first_plan;
  options.ga.start = {{fixed_heading_rad, fixed_speed_mps}};
  if (warm) options.ga.start.push_back({plan_->choice.heading_rad, plan_->choice.speed_mps});
  // a stream of its own for every plan, in plan order: the same match plans the same
  options.ga.seed = seed_ * 0x9e3779b97f4a7c15ULL + counters_.plans + 1;
  ++counters_.plans;
  const Result<planning::Refinement> r = planning::refine(q, 2, options);
  if (!r || !r->found) {
    ++counters_.fallbacks;
    plan_ = Plan{fixed, now_s, problem.ball, problem.destination};
    return fixed;
  }
  ApproachChoice best{r->values.at(kHeadingAtBallId), r->values.at(kSpeedAtBallId), r->predicted_s,
                      fixed.fixed_predicted_s, true};
  // the fixed subgoal is a candidate too: the GA need not find it
  if (fixed_s && *fixed_s <= best.predicted_s) best = fixed;
  // the last plan, seen from here, stays unless the new one is clearly quicker
  // (a plan that flips between two near-equal headings drives neither) — and
  // never once the fixed subgoal is predicted quicker than it
  if (plan_ && plan_->choice.refined) {
    if (const auto last_s = predicted(plan_->choice.heading_rad, plan_->choice.speed_mps);
        last_s && *last_s <= best.predicted_s + options_.switch_gain_s && (!fixed_s || *last_s < *fixed_s)) {
      best = plan_->choice;
      best.predicted_s = *last_s;
      best.fixed_predicted_s = fixed.fixed_predicted_s;
    }
  }
  plan_ = Plan{best, now_s, problem.ball, problem.destination};
  return best;
}

}  // namespace midsize::agents
