#pragma once
// Percept generation: what each robot's sensors report about a (possibly
// delayed) snapshot of the world.

#include <array>
#include <vector>

#include "detail/random.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/percept.hpp"
#include "midsize/sim/world_state.hpp"

namespace midsize::sim::detail {

inline constexpr int kMaxRobots = 22;

/// The positions perception needs, kept for every recent step so a sensing
/// delay can look back.
struct Snapshot {
  double time_s = 0.0;
  Vec2 ball;
  std::array<Pose2, kMaxRobots> robots{};
};

/// The correlated errors of one robot's perception, one process per axis and object.
struct PerceptionNoise {
  std::array<GaussMarkov, 3> own{};  // x, y, heading
  double own_last_s = 0.0;
  std::array<GaussMarkov, 2> ball{};
  double ball_last_s = 0.0;
  std::vector<std::array<GaussMarkov, 2>> robots;  // by RobotId
  std::vector<double> robots_last_s;
};

class Perception {
 public:
  explicit Perception(const MatchModel& model);

  /// Fills `out` for robot `self` at sim time `now_s` from `seen` (the world
  /// `delay` ago) and `now` (the current state, for odometry and range rays).
  void make(RobotId self, const Snapshot& seen, const WorldState& now, double now_s, Rng& rng,
            PerceptionNoise& noise, Percept& out) const;

  PerceptionNoise make_noise() const;

 private:
  bool line_of_sight(RobotId self, int target, Vec2 from, Vec2 to, const Snapshot& s) const;
  void range_rays(RobotId self, const WorldState& now, Vec2 heading, Rng& rng, Percept& out) const;

  const MatchModel& model_;
  std::vector<double> occlusion_radius_m_;      // by RobotId
  std::vector<double> cos_half_fov_;            // by RobotId
  std::vector<std::vector<Vec2>> ray_offsets_;  // by RobotId: (cos, sin) of each ray's angle
};

}  // namespace midsize::sim::detail
