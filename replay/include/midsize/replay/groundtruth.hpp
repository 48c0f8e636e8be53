#pragma once
/// Ground truth for recordings: `midsize-replay groundtruth` re-simulates a
/// match and computes the camera frames it would have produced (they depend
/// only on the world state and the seed), with their accuracy; `eval`
/// scores frames that were recorded live.

#include <optional>
#include <string>

#include "midsize/groundtruth/evaluation.hpp"
#include "midsize/wire/log.hpp"

namespace midsize::replay {

struct GroundTruthReplay {
  groundtruth::Accuracy accuracy;
  std::uint64_t frames = 0;
  std::optional<std::string> error;  // the recording cannot be re-simulated, or the cameras fail
  std::string written;               // the log written with the frames added ("" if none)
};

/// Re-simulates the recording with the match's cameras; with `out_path`,
/// writes a copy of the log with a ground-truth record after the world
/// record of each frame's cycle.
/// `progress` counts per cent of the log read.
GroundTruthReplay compute_groundtruth(wire::LogReader& log, const std::string& out_path = "",
                                      const ProgressFn& progress = {});

/// A recorded ground-truth record as the camera system's frame and the
/// exact state it was taken at (for scoring).
void from_record(const v1::GroundTruthRecord& rec, const sim::MatchModel& model,
                 groundtruth::Frame& frame, sim::WorldState& truth);

}  // namespace midsize::replay
