#pragma once
/// The team radio's payload: one SharedBelief (proto/midsize/v1/team.proto)
/// per message. The inbox checks what arrives — a payload that does not
/// decode, names another sender, or is older than one already heard is
/// ignored and counted, never trusted.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include "midsize/v1/midsize.pb.h"
#include "midsize/v1/team.pb.h"

namespace midsize::agents {

/// Largest payload a SharedBelief with pose, ball and four opponents takes (bytes).
inline constexpr std::size_t kSharedBeliefBudgetBytes = 150;

std::string encode(const v1::SharedBelief& message);

struct RadioCounters {
  std::uint64_t accepted = 0;
  std::uint64_t garbage = 0;  // not a SharedBelief, wrong sender, values out of range
  std::uint64_t stale = 0;    // repeated or older sequence, or too old a stamp
};

class RadioInbox {
 public:
  /// `teammates`: the numbers of the other robots of the team.
  RadioInbox(std::set<std::uint32_t> teammates, double timeout_s)
      : teammates_(std::move(teammates)), timeout_s_(timeout_s) {}
  /// The message if it is to be believed, at sim time `now_s`.
  std::optional<v1::SharedBelief> accept(const v1::RadioMessage& message, double now_s);
  const RadioCounters& counters() const { return counters_; }

 private:
  std::set<std::uint32_t> teammates_;
  double timeout_s_;
  std::map<std::uint32_t, std::pair<std::uint32_t, std::uint32_t>> last_sequence_;  // (session, seq)
  RadioCounters counters_;
};

}  // namespace midsize::agents
