#pragma once
/// What a recording says: a summary for `midsize-replay info`, and the
/// determinism check for `midsize-replay validate`.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "midsize/match/match_core.hpp"
#include "midsize/wire/log.hpp"

namespace midsize::replay {

struct LogSummary {
  std::string match_name;
  std::string teams[2];
  std::map<std::string, int> robot_types;  // type name -> robots of that type
  std::uint64_t seed = 0;
  std::string mode;                             // sync or realtime
  double duration_s = 0.0;                      // sim time of the last world record
  std::uint64_t cycles = 0;                     // world records
  int score[2] = {0, 0};                        // from the last world record's referee state
  std::string phase;                            // the referee's phase at the end
  std::map<std::string, int> events;            // event kind -> count
  std::map<std::string, int> referee_commands;  // referee command -> count
  std::map<std::string, int> records;           // record kind -> count
  /// Why a second run with the same seed and bots could differ, one line per
  /// reason ("cycle N: team number: what"), from the NOT_REPRODUCIBLE events.
  std::vector<std::string> not_reproducible;
  bool reproducible() const { return not_reproducible.empty(); }
  bool ended = false;  // the log holds the MATCH_ENDED event (a killed server's does not)
  wire::ReadReport read;
};

LogSummary summarize(wire::LogReader& log);
/// The same built record by record, for passes that read the log for more:
/// start from the header, add every record, then set `read`.
LogSummary summary_of_header(const v1::LogHeader& header);
void add_to_summary(const v1::LogRecord& record, LogSummary& summary);
/// An event kind without its prefix ("REFEREE", "CYCLE_TIMEOUT").
std::string event_kind_name(v1::EventKind kind);

struct ValidationResult {
  bool identical = false;
  std::uint64_t cycles_checked = 0;
  std::optional<std::uint64_t> first_divergent_cycle;
  std::string message;  // one line for people
};

/// Writes one table per record kind — world_ball, world_robots, percepts,
/// inputs, telemetry (each robot's belief, intention and named interceptor
/// per cycle), events, radio, refbox, groundtruth — as CSV into `csv_dir`
/// and/or as JSON lines into `jsonl_dir` ("" skips that form; folders are
/// created). Columns and units: docs/recording.md#export. The files
/// written, or the problem in words.
struct ExportResult {
  std::vector<std::string> files;
  std::optional<std::string> error;
};
ExportResult export_tables(wire::LogReader& log, const std::string& csv_dir, const std::string& jsonl_dir = "");

/// The match re-run from a recording, record by record: inputs are applied
/// at their cycle, and each world record is stepped to and compared.
class Resimulation {
 public:
  struct Divergence {
    std::uint64_t cycle = 0;
    std::string message;
  };
  explicit Resimulation(const sim::MatchModel& model);  // the model must outlive it
  /// Applies one record; the divergence when the world differs from it.
  std::optional<Divergence> feed(const v1::LogRecord& record);
  /// The match being re-run (e.g. to enable its cameras before the first record).
  match::MatchCore& core() { return core_; }
  const sim::Simulation& simulation() const { return core_.simulation(); }
  std::uint64_t cycles_checked() const { return cycles_checked_; }

 private:
  match::MatchCore core_;
  std::uint64_t cycles_checked_ = 0;
};

/// A recording's identity (match, seed, start, world records, the last
/// world record's cycle and state hash): what a report computed from it
/// (the oracle's) names, so that it is never read against another.
nlohmann::json recording_identity(wire::LogReader& log);

/// Re-simulates the match from the recorded model, seed and inputs, and
/// compares the world after every recorded cycle (state hash, ball and robot
/// poses) with the recording; the first cycle that differs, or none.
ValidationResult validate(wire::LogReader& log);

}  // namespace midsize::replay
