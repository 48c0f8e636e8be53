#pragma once
/// Subgoal refinement of the approach to the ball (the seed's Ch. 5): the
/// heading and speed the robot arrives at the ball with are chosen to
/// minimise the predicted time of the approach (goToPose onto the ball) and
/// the dribble that follows it, with the robot type's learned models — the
/// sequence Table 5.1 refines, as `midsize-learn reproduce ch5` and the
/// AGILO's `--refine on` share it (docs/bots.md, "Refined approach").

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "midsize/agents/time_model.hpp"
#include "midsize/models/model_tree.hpp"
#include "midsize/planning/sequence.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::agents {

/// The two actions' models of one robot type.
struct ApproachModels {
  models::ModelTree go_to_pose;  // Table 4.1's features (go_to_pose_features)
  models::ModelTree dribble;     // dribbleBall: v, dist, angle_to (go_to_position_features)

  /// <models_dir>/<type>_goToPose.json and <type>_dribbleBall.json; refused,
  /// naming the file and why, when one is missing, is no model tree, has
  /// other features or says it is another action's or another type's.
  static Result<ApproachModels> load(const std::string& models_dir, const std::string& robot_type);
  /// The shipped ones (config/models/), parsed once per process and shared.
  static Result<std::shared_ptr<const ApproachModels>> shipped(const std::string& robot_type);
};

/// Where an approach is refined: the robot now, a ball lying still, and
/// where the dribble after it ends.
struct ApproachProblem {
  RobotMotion robot;
  Eigen::Vector2d ball = Eigen::Vector2d::Zero();         // m
  Eigen::Vector2d destination = Eigen::Vector2d::Zero();  // m
  double stand_off_m = 0.35;            // the approach's goal: this far behind the ball along the heading
  double max_speed_at_ball_mps = 0.3;   // the free speed's range is [0, this]
};

/// The ids of the sequence's free parameters.
inline constexpr int kHeadingAtBallId = 1;  // rad, [−π, π), periodic
inline constexpr int kSpeedAtBallId = 2;    // m/s

/// The approach's goal position for a heading at the ball.
Eigen::Vector2d approach_point(const ApproachProblem& problem, double heading_rad);
/// goToPose onto approach_point(φ) arriving at (φ, v), then dribbleBall from
/// there to the destination: the heading and the speed free. `models` must
/// outlive the sequence.
planning::Sequence approach_then_dribble(const ApproachModels& models, const ApproachProblem& problem);

/// The subgoal an approach drives for.
struct ApproachChoice {
  double heading_rad = 0;
  double speed_mps = 0;
  double predicted_s = 0;        // approach and dribble, predicted, with this choice
  double fixed_predicted_s = 0;  // the same with the fixed subgoal
  bool refined = false;          // false: the fixed subgoal (no plan, or nothing predicted better)
};

/// What the planner did so far.
struct PlannerCounters {
  std::uint32_t plans = 0;      // refinements run
  std::uint32_t reused = 0;     // cycles that reused the plan
  std::uint32_t fallbacks = 0;  // refinements that found no valid choice: the fixed subgoal
};

struct PlannerOptions {
  double replan_s = 0.5;            // plan again at the latest after this much sim time
  double ball_moved_m = 0.3;        // ... or once the ball lies this far from where it was planned for
  double destination_moved_m = 0.3; // ... or the destination this far
  double switch_gain_s = 0.1;       // a new plan replaces the last one only when predicted this much quicker
  /// The GA's budget. The seed's stop (50 generations without a better
  /// best) costs about 2 ms a plan, more than a bot's cycle can spare at
  /// a few plans a second per robot; a bot's first plan of an approach
  /// stops after 10 (within 1 % of the seed's optimum in 97 % of Table 5.1's
  /// problems), and a replan starts from the last plan and the fixed
  /// subgoal with 10 individuals per parameter (docs/bots.md measures both).
  /// Each plan's GA seed is derived from the planner's seed and the plan's number.
  planning::GaOptions first_plan = budget(25, 10, 100);
  planning::GaOptions replan = budget(10, 10, 50);

  static planning::GaOptions budget(int population_per_parameter, int stall_generations, int max_generations) {
    planning::GaOptions o;
    o.population_per_parameter = population_per_parameter;
    o.stall_generations = stall_generations;
    o.max_generations = max_generations;
    return o;
  }
};

/// Plans an approach's subgoal by refinement and reuses the plan until
/// something changes (PlannerOptions), so that a bot plans a few times a
/// second, not every cycle. Deterministic: each plan's GA seed derives from
/// `seed` and the plan's number.
class ApproachPlanner {
 public:
  ApproachPlanner(std::shared_ptr<const ApproachModels> models, std::uint64_t seed, PlannerOptions options = {});
  /// The subgoal for this cycle at sim time `now_s`: the last plan, or a
  /// new one (see PlannerOptions). Among the refined optimum, the last plan
  /// and `fixed`, the quickest predicted — the last plan kept unless beaten
  /// by switch_gain_s, never when `fixed` is predicted quicker. A refinement that is refused or finds nothing falls
  /// back on `fixed` (counted).
  ApproachChoice choose(double now_s, const ApproachProblem& problem, double fixed_heading_rad,
                        double fixed_speed_mps);
  /// Forget the plan: the next choose plans afresh (the approach ended).
  void forget() { plan_.reset(); }
  const PlannerCounters& counters() const { return counters_; }

 private:
  struct Plan {
    ApproachChoice choice;
    double made_s = 0;
    Eigen::Vector2d ball, destination;
  };
  std::shared_ptr<const ApproachModels> models_;
  std::uint64_t seed_;
  PlannerOptions options_;
  std::optional<Plan> plan_;
  PlannerCounters counters_;
};

}  // namespace midsize::agents
