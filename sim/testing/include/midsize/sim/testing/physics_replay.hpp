#pragma once
/// The bare physics of a match: the same Box2D world the simulation builds,
/// stepped with recorded body inputs and nothing else. The sim benchmark
/// divides a full run's time by this to measure the core's own overhead.

#include <memory>
#include <vector>

#include "midsize/sim/simulation.hpp"

namespace midsize::sim {

class PhysicsReplay {
 public:
  /// Builds the match's world and moves every body that `start` has away
  /// from its start pose there, as Simulation::place_robot/place_ball do.
  PhysicsReplay(const MatchModel& model, const WorldState& start);
  ~PhysicsReplay();
  /// Sets the recorded velocities (ball first) and takes one Box2D step.
  void step(const BodyInput* inputs, std::size_t count);
  /// True when every body sits exactly where the simulation's state has it.
  bool matches(const WorldState& state) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace midsize::sim
