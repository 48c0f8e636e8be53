#pragma once
/// Episodes from data that did not come from midsize's episode runner: the
/// approachBall episodes a match recording holds (a robot's telemetry says
/// it goes for the ball; the episode ends when the ball is at its handler).
/// Datasets from a real robot's CSV or ARFF are read by models/dataset.hpp.

#include <string>
#include <vector>

#include "midsize/experiments/episodes.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::experiments {

struct ImportedEpisodes {
  std::vector<Episode> episodes;  // reached ones, in the order they ended; true states at 10 Hz
  int interrupted = 0;            // the intention changed or play stopped first
  int unfinished = 0;             // still under way when the log ended
};

/// Cuts approachBall episodes out of a .mslog: from the first cycle a robot
/// intends APPROACH_BALL in running play to the first cycle it touches the
/// ball within 0.6 rad of its heading. `robot_type` ("" = every robot)
/// keeps one type's. A log that cannot be read, or is damaged, is refused.
Result<ImportedEpisodes> approach_episodes_from_log(const std::string& path,
                                                    const std::string& robot_type = {});

}  // namespace midsize::experiments
