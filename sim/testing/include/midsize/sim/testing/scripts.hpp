#pragma once
/// Scripted controllers that drive every robot of a match in-process: the
/// fixed command scripts of the benchmark and the golden-hash test, and the
/// simplest percept-driven players for a demonstration match.

#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>
#include <vector>

#include "midsize/sim/simulation.hpp"

namespace midsize::sim {

enum class ScriptKind : std::uint8_t {
  kSpread,     // each robot roams its own zone of the field: robots rarely touch
  kContested,  // every robot crowds the ball: contacts most of the time
  kChase,      // percept-driven: a goalie, and field players that chase and kick the ball
};

/// Parses "spread", "contested" or "chase"; false when unknown.
bool parse_script_kind(std::string_view name, ScriptKind& out);

/// Commands every robot of a simulation once per control cycle. Spread and
/// contested read the true world state (they are test fixtures, not bots);
/// chase reads only each robot's own percept. All of them send a radio
/// message of `radio_payload_bytes` per robot at 10 Hz.
/// Where the players' commands and start placements go.
struct PlayerOutputs {
  std::function<void(RobotId, const Command&)> command;  // the payload is valid during the call
  std::function<void(RobotId, Pose2)> place;
};

class ScriptedPlayers {
 public:
  ScriptedPlayers(const MatchModel& model, ScriptKind kind, std::size_t radio_payload_bytes = 120);
  ~ScriptedPlayers();
  /// Submits to the simulation directly.
  void command_all(Simulation& sim);
  /// Reads the simulation, hands the commands to `out` (a match::MatchCore's apply).
  void command_all(const Simulation& sim, const PlayerOutputs& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace midsize::sim
