#pragma once
// The server's recorder: every match into one log file (replay/log.hpp),
// flushed to the kernel once per simulated second, so a server that is
// killed loses at most the last second.

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "midsize/replay/log.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/sim/world_state.hpp"

namespace midsize::server::detail {

class Recorder {
 public:
  /// Creates `dir` if needed and the log in it; nullptr with `error` set on failure.
  static std::unique_ptr<Recorder> open(const std::string& dir, const sim::MatchModel& model,
                                        const v1::MatchInfo& info, sim::MatchMode mode,
                                        double speed, const std::string& options,
                                        std::string* error);

  /// The world record from the serialized WorldFrame (built once per cycle by
  /// the server) and the state hash; once per simulated second also an index
  /// entry and both teams' radio counters, then a flush.
  void world(const sim::Simulation& sim, std::string_view frame_bytes);
  /// A percept record from the serialized Percept, as it went to the robot.
  void percept(const sim::WorldState& w, std::size_t robot, std::string_view percept_bytes);
  /// An input, with the cycle it takes effect in (the world's current cycle),
  /// for robot index `robot` (its team and number are filled in) or none (-1).
  void input(const sim::WorldState& w, int robot, const v1::InputRecord& in);
  /// The same for an agent's command, the most frequent input (built as wire bytes).
  void command(const sim::WorldState& w, int robot, const v1::Command& c);
  void event(const sim::WorldState& w, const v1::MatchEvent& e);
  void groundtruth(const sim::WorldState& w, const v1::GroundTruthRecord& g);
  void refbox(const sim::WorldState& w, int team, const std::string& peer, const std::string& json,
              const std::optional<std::string>& refusal);
  /// Closes the log and renames it to carry the score; the final path.
  std::string finish(int score0, int score1);

  const std::string& path() const { return path_; }
  bool failed() const { return writer_->failed(); }

 private:
  Recorder() = default;
  void write(const sim::WorldState& w, v1::LogRecord& r);

  const sim::MatchModel* model_ = nullptr;
  std::unique_ptr<replay::LogWriter> writer_;
  std::string dir_, stem_, path_;
  std::int64_t flushed_second_ = -1;
  v1::LogRecord scratch_;
  std::string bytes_, inner_, command_;  // hand-built records of the hot paths
};

}  // namespace midsize::server::detail
