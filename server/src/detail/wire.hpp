#pragma once
// Conversions between the simulation core's types and the wire messages.

#include "midsize/sim/match_model.hpp"
#include "midsize/sim/percept.hpp"
#include "midsize/sim/world_state.hpp"
#include "midsize/v1/midsize.pb.h"

namespace midsize::server::detail {

v1::MatchInfo match_info(const sim::MatchModel& model, sim::MatchMode mode);
void to_wire(const sim::Percept& p, v1::GameState state, v1::Percept& out);
void to_wire(const sim::MatchModel& model, const sim::WorldState& w, v1::GameState state,
             v1::WorldFrame& out);

}  // namespace midsize::server::detail
