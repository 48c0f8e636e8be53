#pragma once
/// Subgoal assertion (the seed's Ch. 6, Algorithms 5 and 6): an action that
/// a learned failure model predicts will fail in its new context (goToPose
/// onto a ball: it bumps the ball before it has the pose) becomes two legs
/// of the same action through an intermediate pose — a subgoal from which
/// the second leg is predicted to succeed — chosen, with the action's
/// duration model, to minimise the two legs' summed predicted time.
///
/// A pose here is (x m, y m, φ rad, v m/s): where, facing which way and how
/// fast. The models are callbacks over two poses, so that any action's
/// features and models serve (agents' goToPose features and trees do in
/// midsize).

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "midsize/planning/optimize.hpp"
#include "midsize/planning/sequence.hpp"

namespace midsize::planning {

using Pose = std::array<double, 4>;  // x m, y m, φ rad, v m/s

struct LegModels {
  /// The leg's predicted time (s) from `from` to `to`; nothing: unknown.
  std::function<std::optional<double>(const Pose& from, const Pose& to)> duration;
  /// The failure model: true where the leg is predicted to succeed.
  std::function<bool(const Pose& from, const Pose& to)> succeeds;
  /// The first leg's constraint (optional): true where the leg to the
  /// subgoal keeps clear of what the second leg is for (the ball); empty:
  /// any first leg.
  std::function<bool(const Pose& from, const Pose& to)> first_leg_clear;
};

struct AssertionOptions {
  /// kSampling is the seed's (1000 subgoals drawn from the region predicted
  /// to succeed); kGenetic the refinement's GA, an invalid subgoal scoring 0
  /// (Alg. 6). kAnalytic is refused: with x and y free, dist and the angles
  /// are not affine in them on any box (App. C.3.4).
  Optimizer optimizer = Optimizer::kSampling;
  int samples = 1000;       // sampling: valid subgoals to draw
  int max_draws = 100000;   // sampling: draws at most, valid or not
  GaOptions ga;
  std::uint64_t seed = 1;   // sampling's draws; the GA's is ga.seed
  /// How far from the subgoal the first leg may end (x, y, φ, v): it is
  /// valid only where the second leg is predicted to succeed from the
  /// subgoal and from every corner of that box round it. Zero: the subgoal
  /// alone (the seed's) — where the optimum lies on the border of the
  /// region predicted to succeed, which is where the failure model errs most.
  std::array<double, 4> margin{0, 0, 0, 0};
  /// The subgoal's ranges: x, y (the field), φ ([−π, π), periodic), v.
  std::array<Range, 4> ranges{Range{-4, 4}, Range{-2.5, 2.5}, Range{-3.141592653589793, 3.141592653589793, true},
                              Range{0, 1}};
};

struct Assertion {
  bool needed = false;      // the direct leg was predicted to fail
  bool found = false;       // needed, and a subgoal predicted to succeed was found
  Pose subgoal{};           // when found
  double predicted_s = 0;   // found: both legs; not needed: the direct leg
  double direct_predicted_s = 0;
  Optimizer used = Optimizer::kSampling;
  std::size_t evaluations = 0;  // duration model calls
  std::size_t draws = 0;        // sampling: subgoals drawn
  std::size_t valid = 0;        // of them, predicted to succeed
};

/// Whether `via` is a valid subgoal from `start` to `goal`: the first leg
/// clear (where the models constrain it) and the second predicted to
/// succeed from `via` and from every corner of `margin` round it — what
/// assert_subgoal asks of every candidate, and a bot of its last subgoal
/// once the goal has moved.
bool subgoal_valid(const LegModels& models, const Pose& start, const Pose& via, const Pose& goal,
                   const std::array<double, 4>& margin);

/// Algorithm 5 for one approach: the direct leg when it is predicted to
/// succeed, else the best subgoal. Refused, with the reason, for a
/// non-finite pose, an empty or inverted range, models missing, or the
/// analytic optimiser. Needed but nothing valid found: `found` false (the
/// caller approaches directly and says so).
Result<Assertion> assert_subgoal(const LegModels& models, const Pose& start, const Pose& goal,
                                 const AssertionOptions& options = {});

}  // namespace midsize::planning
