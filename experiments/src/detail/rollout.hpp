#pragma once
// The counterfactual approach both the static experiment (Ch. 7, Q2/Q3) and
// the oracle for recordings measure "who really was quickest" with: from
// the simulation's present state, one robot approaches the ball alone with
// midsize's own brain of its type, the robots named to stand stand.

#include <cstdint>
#include <vector>

#include "midsize/sim/match_model.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/v1/midsize.pb.h"

namespace midsize::experiments::detail {

/// The Welcome of robot (team, number) of `match` with its teammates left
/// out: alone in its team, it goes for the ball whoever else is nearer.
v1::Welcome solo_welcome(const v1::MatchInfo& match, std::uint32_t team, std::uint32_t number);

/// The referee state of running play in the first half (a roll-out's percepts).
const v1::RefereeState& running_play();

/// Robot `robot` approaches the ball from the present state of `sim`: a
/// fresh bot of its type (the real brain, knowing nothing of before), told
/// `welcome` and `referee`, driven from the true state as in the episodes
/// its model was learned from; each robot in `standing` is commanded to
/// stand every cycle. Its time (s) until the ball is at its handler (or
/// kicked), or infinity after `timeout_s` — or, with `out_of_play_ends`,
/// once the ball is wholly over a line (the referee would stop the play
/// there; the simulation alone has no referee).
double roll_out_approach(sim::Simulation& sim, const sim::MatchModel& model, const v1::Welcome& welcome,
                         sim::RobotId robot, const std::vector<sim::RobotId>& standing,
                         const v1::RefereeState& referee, double timeout_s, bool out_of_play_ends = false);

}  // namespace midsize::experiments::detail
