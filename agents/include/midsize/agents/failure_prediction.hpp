#pragma once
/// Predicting that implicit coordination is about to fail (the seed's Q5,
/// Figs. 7.10–7.11): a C4.5 tree, learned from a team's own logs, that
/// reads the times a robot predicts for its teammates and says whether
/// more or fewer than one robot will go. A small gap between the two best
/// times is the main sign: the errors of the robots' beliefs can swap them.
///
/// A robot that predicts failure falls back on the locker-room agreement
/// (the seed's proposal): of the two players with the best predicted times,
/// the higher number goes — whatever each believes the smaller time is.

#include <memory>
#include <string>
#include <vector>

#include "midsize/agents/time_model.hpp"
#include "midsize/models/decision_tree.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::agents {

class FailurePredictor {
 public:
  /// The tree's features, in column order: the gap between the two best
  /// times (s), the best time (s), the gap between the best and the third
  /// (s), and the observer's own rank among them (0 the best, 1, 2, ...).
  /// A gap without a second or third player, and every time, is capped at
  /// kCapS, so "nobody else" reads as a wide gap.
  static const std::vector<std::string>& feature_names();
  static constexpr double kCapS = 30.0;
  /// The classes, in the tree's order.
  static const std::vector<std::string>& class_names();  // Fail, Success
  static std::vector<double> features(const std::vector<Candidate>& times, std::uint32_t observer);

  /// Refuses a tree over other features or classes, naming them.
  static Result<FailurePredictor> of(models::DecisionTree tree, const std::string& file = {});
  static Result<FailurePredictor> from_file(const std::string& path);

  /// Fewer than two candidates never fail: nobody can be confused with anybody.
  bool predicts_failure(const std::vector<Candidate>& times, std::uint32_t observer) const;
  /// The locker-room choice: of the two best in `times`, the higher number.
  static std::uint32_t locker_room_choice(const std::vector<Candidate>& times);
  const models::DecisionTree& tree() const { return tree_; }

 private:
  explicit FailurePredictor(models::DecisionTree tree) : tree_(std::move(tree)) {}
  models::DecisionTree tree_;
};

}  // namespace midsize::agents
