#pragma once
/// Conversions between the simulation core's, the referee's and the cameras'
/// types and the wire messages (proto/midsize/v1), for everything that
/// serves, records or reads a match.

#include <optional>
#include <string>

#include "midsize/groundtruth/frame.hpp"
#include "midsize/referee/referee.hpp"
#include "midsize/sim/command.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/percept.hpp"
#include "midsize/sim/world_state.hpp"
#include "midsize/v1/log.pb.h"
#include "midsize/v1/midsize.pb.h"

namespace midsize::wire {

v1::MatchInfo match_info(const sim::MatchModel& model, sim::MatchMode mode);

/// The robot of a team (its wire value, 0 or 1) with that player number; none when there is none.
std::optional<sim::RobotId> find_robot(const sim::MatchModel& model, std::uint32_t team,
                                       std::uint32_t number);

/// The robot an agent's Hello asks for, or the refusal (code and words).
/// An empty expected token accepts any.
struct AgentClaim {
  std::optional<sim::TeamId> team;    // set once the team is known
  std::optional<sim::RobotId> robot;  // set when the claim is granted
  v1::ErrorCode refusal = v1::ERROR_CODE_UNSPECIFIED;
  std::string message;
};
AgentClaim resolve_agent(const sim::MatchModel& model, const std::string (&team_tokens)[2],
                         const std::string& team, std::uint32_t number, const std::string& token,
                         const std::string& robot_type);

/// The core's command from the wire's; the payload span points into `c`.
sim::Command from_wire(const v1::Command& c);
/// The wire's command for the core's (scripted players, in-process).
void to_wire(const sim::Command& c, v1::Command& out);
/// Names a robot in an input record (its team and number).
void to_input(const sim::MatchModel& model, sim::RobotId robot, v1::InputRecord& out);
/// The words to refuse a submitted command with, when the core refused any part of it.
std::optional<std::string> command_refusal(const sim::CommandResult& r);
void to_wire(const sim::Percept& p, const v1::RefereeState& referee, v1::Percept& out);
void to_wire(const sim::MatchModel& model, const sim::WorldState& w,
             const v1::RefereeState& referee, v1::WorldFrame& out);

v1::RefereeCommand to_wire(referee::Command c);
/// The referee's command for a wire value; nullopt for NONE or an unknown value.
std::optional<referee::Command> from_wire(v1::RefereeCommand c);
/// What robots and observers are told of the referee; `state` is the server's.
void to_wire(const referee::State& r, v1::GameState state, v1::RefereeState& out);
void to_wire(const referee::Event& e, const sim::WorldState& w, v1::MatchEvent& out);
/// A ground-truth frame taken at world state `w` (its cycle).
void to_wire(const groundtruth::Frame& f, const sim::WorldState& w, v1::GroundTruthFrame& out);
/// The log's record of it: the frame and the exact state it was taken at.
void to_record(const sim::MatchModel& m, const groundtruth::Frame& f, const sim::WorldState& w,
               v1::GroundTruthRecord& out);
void to_wire(const sim::BallState& b, v1::BallState& out);
/// A server event at world state `w`, about `robot` (or none).
void to_event(const sim::MatchModel& m, const sim::WorldState& w, v1::EventKind kind,
              std::optional<sim::RobotId> robot, const std::string& text, v1::MatchEvent& out);

}  // namespace midsize::wire
