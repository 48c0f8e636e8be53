#pragma once
// The recorder: a served or in-process match into one log file (log.hpp),
// flushed to the kernel once per simulated second in whole records, so a
// server that is killed loses at most the last second and its log ends on a
// record boundary.

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "midsize/wire/log.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/sim/world_state.hpp"

namespace midsize::wire {

class Recorder {
 public:
  /// Creates `dir` if needed and the log in it; or why it cannot.
  static Result<std::unique_ptr<Recorder>> open(const std::string& dir,
                                                const sim::MatchModel& model,
                                                const v1::MatchInfo& info, sim::MatchMode mode,
                                                double speed, const std::string& options);

  /// The world record from the serialized WorldFrame (built once per cycle by
  /// the server) and the state hash; once per simulated second also an index
  /// entry and both teams' radio counters, then a flush.
  void world(const sim::Simulation& sim, std::string_view frame_bytes);
  /// A percept record from the serialized Percept, as it went to the robot.
  void percept(const sim::WorldState& w, std::size_t robot, std::string_view percept_bytes);
  /// An input as it took effect on world `w`: its effective cycle, team and
  /// number are set (match::MatchCore's input log hands it over so).
  void input(const sim::WorldState& w, const v1::InputRecord& in);
  void event(const sim::WorldState& w, const v1::MatchEvent& e);
  void groundtruth(const sim::WorldState& w, const v1::GroundTruthRecord& g);
  void refbox(const sim::WorldState& w, int team, const std::string& peer, const std::string& json,
              const std::optional<std::string>& refusal);
  /// Closes the log and renames it to carry the score; the final path. A log
  /// that could not be written whole is named "…_incomplete.mslog" instead.
  std::string finish(int score0, int score1);

  /// Hands every record so far to the kernel (world() does so once per simulated second).
  void flush() { writer_->flush(); }
  const std::string& path() const { return path_; }
  bool failed() const { return writer_->failed(); }
  /// Why the log could not be written (disk full, I/O error), once it could not.
  const std::optional<std::string>& error() const { return writer_->error(); }

 private:
  Recorder() = default;
  void write(const sim::WorldState& w, v1::LogRecord& r);

  const sim::MatchModel* model_ = nullptr;
  std::unique_ptr<LogWriter> writer_;
  std::string dir_, stem_, path_;
  std::int64_t flushed_second_ = -1;
  v1::LogRecord scratch_;
  std::string bytes_, inner_;  // hand-built records of the hot paths
};

}  // namespace midsize::wire
