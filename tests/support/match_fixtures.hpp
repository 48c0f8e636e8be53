#pragma once
// Shared fixtures: small match files written inline, loaded or the test fails.

#include <gtest/gtest.h>

#include <string>

#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/simulation.hpp"

namespace midsize::test {

/// Loads YAML text with the shipped config; fails the test with the loader's message.
inline sim::MatchModel load_or_fail(const std::string& yaml) {
  sim::LoadResult r = sim::load_match_string(yaml);
  if (!r) {
    ADD_FAILURE() << "match did not load: " << r.error().message();
    return {};
  }
  return *r;
}

/// A match on the msl field with the given team robot lists (YAML flow lists)
/// and extra top-level YAML.
inline std::string match_yaml(const std::string& team0, const std::string& team1,
                              const std::string& extra = "") {
  return "match: {seed: 7}\nfield: {preset: msl}\n" + extra +
         "teams:\n  - {name: a, robots: " + team0 + "}\n  - {name: b, robots: " + team1 + "}\n";
}

/// Perception with no errors and no misses, for tests that check geometry.
inline const char* kExactPerception =
    "perception: {own_position_sigma_m: 0, own_heading_sigma_rad: 0, teammate_sigma_m: 0, "
    "opponent_sigma_m: 0, ball_sigma_m: 0, false_negative_rate: 0, delay_s: 0, "
    "odometry_sigma_rel: 0}\n";

/// Steps the simulation for a span of sim time with one fixed command for a robot.
inline void drive_for(sim::Simulation& s, sim::RobotId id, const sim::Command& c, double seconds) {
  const int cycles = static_cast<int>(seconds / s.model().rates.control_cycle_s + 0.5);
  for (int k = 0; k < cycles; ++k) {
    s.submit(id, c);
    s.advance_cycle();
  }
}

}  // namespace midsize::test
