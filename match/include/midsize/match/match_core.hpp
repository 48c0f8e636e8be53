#pragma once
/// The match: the simulation, the referee and the ground-truth cameras,
/// stepped together, with every input that changes the world taken through
/// one door. Transport-free: the server, the in-process match, the
/// re-simulation of a recording and midsize-sim all run a MatchCore, so
/// what was served is what a recording re-simulates.
///
/// A cycle: apply() the inputs that arrived, then advance_cycle():
///   1. the staged robot inputs take effect, in robot-id order (so the order
///      in which frames arrived over TCP never reaches the world, nor the
///      radio's random draws), each reported to the input log;
///   2. every physics step of the cycle: the physics, then the referee (it
///      judges each step and may place the ball), then the cameras (a frame
///      due at this step is noted);
///   3. the cycle count and the percepts.
/// Operator inputs (placements, referee commands, speed) take effect when
/// they are applied, between two cycles, since the operator is told at once
/// whether they were taken; they are logged then, before the staged robot
/// inputs of the same cycle, which is the order a re-simulation applies them in.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "midsize/match/cameras.hpp"
#include "midsize/referee/referee.hpp"
#include "midsize/sim/command.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/v1/log.pb.h"

namespace midsize::match {

/// Sees every input as it takes effect, in that order, with the world it
/// takes effect on (its cycle is the input's effective cycle).
using InputLog = std::function<void(const sim::WorldState& at, const v1::InputRecord& input)>;
/// Sees what the core made of each robot command as it took effect
/// (refused or clamped values, radio not sent), for telling the robot.
using CommandResults = std::function<void(sim::RobotId robot, const sim::CommandResult& result)>;

class MatchCore {
 public:
  /// The model must outlive the core.
  explicit MatchCore(const sim::MatchModel& model);
  ~MatchCore();
  MatchCore(const MatchCore&) = delete;
  MatchCore& operator=(const MatchCore&) = delete;

  /// Runs the match's ground-truth cameras; the problem in words when they cannot run.
  std::optional<std::string> enable_cameras(const CameraOptions& options);
  void set_input_log(InputLog log) { input_log_ = std::move(log); }
  void set_command_results(CommandResults results) { command_results_ = std::move(results); }

  /// The referee starts the game (the coin toss, the first kick-off).
  void start();

  /// Takes one input: a robot's (command, stopped; team and number name the
  /// robot) is staged for the next cycle boundary and returns nothing; an
  /// operator's (place_ball, place_robot, referee, speed) takes effect now
  /// and returns the refusal in words when it was not taken. The input's
  /// effective cycle is set by the core.
  std::optional<std::string> apply(const v1::InputRecord& input);
  /// A robot's command as it came over the wire (with its telemetry), staged
  /// as apply() stages it, copied once.
  void apply_command(sim::RobotId robot, const v1::Command& command);
  /// A robot's command as the core's type (scripted players in-process).
  void apply_command(sim::RobotId robot, const sim::Command& command);
  /// The robot stops: a zero command, staged like any robot input.
  void apply_stop(sim::RobotId robot);

  /// The staged robot inputs, then one control cycle of physics steps, each
  /// followed by the referee and the cameras, then the percepts.
  void advance_cycle();

  const sim::MatchModel& model() const { return model_; }
  const sim::Simulation& simulation() const { return sim_; }
  const sim::WorldState& state() const { return sim_.state(); }
  const sim::Percept& percept(sim::RobotId robot) const { return sim_.percept(robot); }
  std::uint64_t hash() const { return sim_.hash(); }
  const referee::Referee& referee() const { return referee_; }
  /// The referee's decisions since the last call.
  std::vector<referee::Event> take_referee_events() { return referee_.take_events(); }
  bool game_over() const { return referee_.game_over(); }
  /// The cameras (nullptr unless enabled): their frames of the last cycles.
  Cameras* cameras() { return cameras_.get(); }
  const Cameras* cameras() const { return cameras_.get(); }
  /// Whether a position is inside the barrier by the 0.2 m an operator's placement must keep.
  bool inside_barrier(double x_m, double y_m) const;

 private:
  /// Applies operator_input_ now (its effective cycle set).
  std::optional<std::string> apply_operator();
  void log_input(const v1::InputRecord& input);

  const sim::MatchModel& model_;
  sim::Simulation sim_;
  referee::Referee referee_;
  std::unique_ptr<Cameras> cameras_;
  InputLog input_log_;
  CommandResults command_results_;
  struct Staged {
    sim::RobotId robot;
    v1::InputRecord input;
  };
  std::vector<Staged> staged_;  // robot inputs of the coming cycle, in arrival order
  v1::InputRecord scratch_;         // apply_stop
  v1::Command command_scratch_;     // apply_command of the core's type
  v1::InputRecord operator_input_;  // an operator's input with its effective cycle
};

}  // namespace midsize::match
