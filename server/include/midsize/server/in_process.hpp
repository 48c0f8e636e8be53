#pragma once
/// A match without the network: the simulation core in this process, with
/// one client::Transport per robot, in sync mode. Bots written against
/// client::Transport run unchanged here and over TCP; experiments that need
/// thousands of episodes use this one.
///
/// Single-threaded: a transport's next_percept() returns kTimeout at once
/// while the cycle still waits for another robot's command.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "midsize/client/connection.hpp"
#include "midsize/referee/referee.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/world_state.hpp"

namespace midsize::server {

class InProcessMatch {
 public:
  /// The model must outlive the match. Tokens as in the match file ("" accepts any).
  /// With `record_dir`, the match is recorded there as the server records
  /// (docs/recording.md); throws std::runtime_error when the log cannot be created,
  /// or when the match file asks for live ground truth its cameras cannot give.
  explicit InProcessMatch(const sim::MatchModel& model, const std::string& record_dir = "");
  ~InProcessMatch();
  InProcessMatch(const InProcessMatch&) = delete;
  InProcessMatch& operator=(const InProcessMatch&) = delete;

  /// A new, unjoined transport; join() claims a robot as a Hello would.
  std::unique_ptr<client::Transport> transport();
  const sim::WorldState& state() const;
  const referee::State& referee_state() const;
  /// Every referee decision so far, in order.
  const std::vector<referee::Event>& referee_events() const;
  /// The match log ("" when not recording); once the match has ended (or
  /// finish_recording() was called), its final name with the score.
  const std::string& record_path() const;
  /// Closes the log now, e.g. for a match stopped before its end; the final path.
  const std::string& finish_recording();
  /// Why the log could not be written whole (it is then named …_incomplete.mslog).
  const std::optional<std::string>& record_error() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace midsize::server
