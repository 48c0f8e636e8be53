#pragma once
/// "Who really was quickest" for any recorded match (docs/recording.md,
/// "The oracle"): the match is re-simulated from its recording and, at
/// sampled cycles of free-ball running play, each field player's approach
/// to the ball is rolled out from a snapshot of that instant (it approaches
/// with midsize's own brain of its type, every other robot stands). Each
/// robot's recorded decision — the interceptor its telemetry names for that
/// cycle — is judged against the measured times: correct when the named
/// robot is the quickest of its team, or within `tie_s` of it (a tie,
/// counted as such). `midsize-replay oracle` writes the report next to the
/// recording; `midsize-replay eval` reads it into `quickest_rate`.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "midsize/sim/result.hpp"
#include "midsize/wire/log.hpp"

namespace midsize::experiments {

struct OracleOptions {
  double every_s = 0.5;             // a sample at most this often (sim time), in free-ball play only
  double approach_timeout_s = 20;   // a roll-out not at the ball by then: that robot cannot reach it
  double tie_s = 0.05;              // measured times this close count as a tie
  int jobs = 1;                     // threads for the roll-outs; the report does not depend on it
  std::function<void(const std::string&)> progress;  // lines for people; may be empty
  /// The roll-outs' progress (from any worker thread, one call at a time); may be empty.
  std::function<void(std::size_t done, std::size_t total)> roll_outs;
};

/// Re-simulates `log` and judges its decisions. The report (JSON):
/// {"recording": replay::recording_identity(log), "options": {...}, "teams": [{"name",
/// "samples", "unmeasurable_samples", "decisions", "quickest", "ties",
/// "named_nobody", "quickest_rate", "quickest_ci95"}, ...], "samples":
/// [{"cycle", "t_s", "team", "measured_s": {number: s or null},
/// "named": {number: number}}]}. Refused, naming the problem: a log
/// whose model cannot be decoded, that does not re-simulate (diverges,
/// lost records), or that holds no world record.
Result<nlohmann::json> judge_recording(wire::LogReader& log, const OracleOptions& options);

}  // namespace midsize::experiments
