#pragma once
/// Subgoal assertion for the approach to the ball (the seed's Ch. 6): where
/// the learned collision tree predicts that goToPose onto the pose before
/// the ball will bump the ball, the approach drives through a subgoal from
/// which the tree predicts success (planning::assert_subgoal) — what
/// `midsize-learn reproduce ch6` measures and the AGILO's `--assert on`
/// plays (docs/bots.md, "Asserted approach").

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "midsize/agents/time_model.hpp"
#include "midsize/models/decision_tree.hpp"
#include "midsize/models/model_tree.hpp"
#include "midsize/planning/assertion.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::agents {

/// goToPose's duration tree and its collision tree (Table 4.4) for one robot type.
struct CollisionModels {
  models::ModelTree go_to_pose;
  models::DecisionTree collision;  // classes Fail, Success

  /// <models_dir>/<type>_goToPose.json and <type>_goToPose_collision.json;
  /// refused, naming the file and why, when one is missing, is not the
  /// right kind of tree, or takes other features than goToPose's.
  static Result<CollisionModels> load(const std::string& models_dir, const std::string& robot_type);
  /// The shipped ones (config/models/), parsed once per process and shared.
  static Result<std::shared_ptr<const CollisionModels>> shipped(const std::string& robot_type);
  /// The two models over poses (x, y, φ, v) as the planner asks for them;
  /// they refer to this object.
  planning::LegModels legs() const;
};

/// The first leg's clearance: true where the straight line from one pose to
/// the next passes `ball` by at least `clearance_m`.
std::function<bool(const planning::Pose&, const planning::Pose&)> clear_of(const Eigen::Vector2d& ball,
                                                                             double clearance_m);

/// Where the first leg ends round its subgoal: the pose tolerance of
/// Chapter 4's episodes (0.10 m, 0.25 rad) and 0.1 m/s of speed.
inline constexpr std::array<double, 4> kLegTolerance{0.10, 0.10, 0.25, 0.1};

struct AsserterOptions {
  /// The subgoal's margin: twice the leg's tolerance (Table 6.1's default,
  /// docs/experiments.md measures the trade-off).
  std::array<double, 4> margin{0.20, 0.20, 0.50, 0.20};
  double clearance_m = 0.45;     // the first leg passes the ball by this much (robot half diagonal, ball, 5 cm)
  double goal_moved_m = 0.3;     // plan again once the goal lies this far from where it was planned for ...
  double goal_turned_rad = 0.3;  // ... or its heading turned this far
  int samples = 200;             // a bot's budget: subgoals from the region predicted to succeed ...
  int max_draws = 4000;          // ... in at most this many draws (the experiment: 1000 of 100 000)
};

struct AsserterCounters {
  std::uint32_t plans = 0;       // approaches judged by the tree (at their start, or their goal moved)
  std::uint32_t asserted = 0;    // of them, predicted to fail and given a subgoal
  std::uint32_t no_subgoal = 0;  // predicted to fail, no valid subgoal found: approached directly
  std::uint32_t kept = 0;        // the goal moved, and the subgoal still served it: no new plan
};

/// Judges an approach when it starts or its goal moves, and drives it
/// through the asserted subgoal until the first leg has reached it.
class ApproachAsserter {
 public:
  // A moved goal is judged afresh only when the subgoal no longer serves it
  // (planning::subgoal_valid): a rolling ball moves the goal every cycle.
  ApproachAsserter(std::shared_ptr<const CollisionModels> models, std::uint64_t seed, AsserterOptions options = {});
  /// The pose to drive for now: the subgoal while the first leg is under
  /// way, else nothing (drive for the goal). `goal` is the approach's pose
  /// before the ball, `ball` where the ball lies.
  std::optional<planning::Pose> subgoal(const RobotMotion& robot, const planning::Pose& goal,
                                        const Eigen::Vector2d& ball);
  /// The approach ended: the next one is judged afresh.
  void forget() { plan_.reset(); }
  const AsserterCounters& counters() const { return counters_; }
  /// The last judgement: predicted to fail, and the subgoal if one was found.
  bool predicted_fail() const { return plan_ && plan_->predicted_fail; }

 private:
  struct Plan {
    planning::Pose goal{};
    bool predicted_fail = false;
    std::optional<planning::Pose> subgoal;  // reset once the first leg reached it
  };
  std::shared_ptr<const CollisionModels> models_;
  planning::LegModels legs_;
  std::uint64_t seed_;
  AsserterOptions options_;
  std::optional<Plan> plan_;
  AsserterCounters counters_;
};

}  // namespace midsize::agents
