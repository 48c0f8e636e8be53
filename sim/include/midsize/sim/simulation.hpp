#pragma once
/// The simulation core: one match, stepped in-process with a fixed physics
/// step, no network and no wall clock.
///
/// A control cycle: read each robot's percept(), submit() its command, then
/// advance_cycle(). Commands take effect at the next physics step; percepts
/// are made at every cycle boundary. Nothing runs inside a step but the
/// physics: whatever judges or watches the steps (the referee, the cameras)
/// is called between them by match::MatchCore, which steps a cycle as
/// steps_per_cycle() step() calls and one close_cycle().

#include <cstdint>
#include <memory>
#include <vector>

#include "midsize/sim/command.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/percept.hpp"
#include "midsize/sim/radio.hpp"
#include "midsize/sim/world_state.hpp"

namespace midsize::sim {

/// Velocity set on one body before a physics step: the whole input the
/// core gives Box2D. Recorded to replay the bare physics (sim/testing/physics_replay.hpp).
struct BodyInput {
  float vx = 0.0f;  // m/s, field frame
  float vy = 0.0f;
  float omega = 0.0f;  // rad/s
};

/// Receives the inputs of every step: body 0 is the ball, body 1 + i robot i.
class BodyInputSink {
 public:
  virtual ~BodyInputSink() = default;
  virtual void on_step_inputs(std::uint64_t step, const std::vector<BodyInput>& inputs) = 0;
};

class Simulation;

/// The whole state of a Simulation at a cycle boundary or between steps:
/// every body's transform, velocities and awake flag, the motor lag and
/// set-points, the kicker, every random stream, the Gauss–Markov errors,
/// the percept delay ring, the radio queues and link states, the percepts
/// and the counters. Cheap to copy (shared, immutable); valid only for
/// simulations of the same MatchModel.
class SimulationSnapshot {
 public:
  SimulationSnapshot() = default;
  bool empty() const { return data_ == nullptr; }
  double time_s() const;

 private:
  friend class Simulation;
  struct Data;
  std::shared_ptr<const Data> data_;
};

class Simulation {
 public:
  /// The model must outlive the simulation.
  explicit Simulation(const MatchModel& model);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const MatchModel& model() const { return model_; }
  const WorldState& state() const { return state_; }

  /// Validates and stores a robot's command for the coming cycle. Non-finite
  /// values are rejected (the previous command stays); out-of-range values
  /// are clamped to the type's limits. Both are counted.
  CommandResult submit(RobotId robot, const Command& command);

  /// One physics step of RatesDef::physics_step_s.
  void step();
  /// After the cycle's last step: counts the cycle and makes the percepts.
  void close_cycle();
  /// Steps to the next control-cycle boundary and makes the percepts.
  void advance_cycle();

  /// The robot's percept from the latest cycle boundary.
  const Percept& percept(RobotId robot) const;
  const RadioStats& radio_stats(TeamId team) const;

  /// Puts the ball at a position with a velocity (tests, experiments, restarts).
  void place_ball(Vec2 position_m, Vec2 velocity_mps = {});
  /// Puts a robot at a pose, at rest.
  void place_robot(RobotId robot, Pose2 pose);
  /// Puts a robot at a pose, driving at `velocity_mps` (field frame) and
  /// turning at `omega_radps`; its motor set-points match (an episode's start state).
  void place_robot(RobotId robot, Pose2 pose, Vec2 velocity_mps, double omega_radps);

  /// The promise, tested exactly: two restores (or clones) of one snapshot
  /// run bit-identically, contacts included. A restore builds a fresh Box2D
  /// world and sets every body: Box2D 2.4 keeps its contact cache (warm
  /// starts), its broad-phase tree and its sleep timers out of reach, so a
  /// restored run equals the uninterrupted one only until a contact forms
  /// or a body would fall asleep (docs/learning.md measures how long).
  /// Touching contacts begin again at the first step after a restore.
  SimulationSnapshot snapshot() const;
  void restore(const SimulationSnapshot& snapshot);
  /// From now on, the command and perception noise of every robot drawn
  /// from `seed`'s streams instead (the state, the Gauss–Markov errors and
  /// the radio's own draws stay): a counterfactual run again under other
  /// noise, to measure how repeatable its outcome is.
  void reseed_noise(std::uint64_t seed);
  /// A new simulation of the same model in this one's state.
  std::unique_ptr<Simulation> clone() const;

  /// Records every step's body inputs into the sink (nullptr: stop recording).
  void set_body_input_sink(BodyInputSink* sink);

  /// 64-bit FNV-1a hash over the exact bits of the world state, the latest
  /// percepts and the radio counters: equal hashes mean identical runs.
  std::uint64_t hash() const;

 private:
  friend class SimulationSnapshot;
  struct Impl;
  const MatchModel& model_;
  WorldState state_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace midsize::sim
