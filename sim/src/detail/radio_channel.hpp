#pragma once
// One team's radio: a link that goes down for random outages (an
// alternating renewal process with exponential up and down times), plus
// independent per-receiver drops, plus a delivery latency. The two are
// split so that the share of delivered messages equals RadioDef::quality:
//   outage time share  = burstiness * (1 - quality)
//   independent drop p = 1 - quality / (1 - outage share).

#include <array>
#include <memory>
#include <span>
#include <vector>

#include "detail/random.hpp"
#include "midsize/sim/command.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/radio.hpp"

namespace midsize::sim::detail {

class RadioChannel {
 public:
  RadioChannel(const RadioDef& def, std::vector<RobotId> members, Rng rng);

  /// Hands a message from `sender` (a member) to the channel at sim time t.
  void send(RobotId sender, int sender_number, std::span<const std::byte> payload, double t);
  /// Moves messages due by sim time t into the receiver's list (cleared first).
  void deliver(RobotId receiver, double t, std::vector<RadioMessage>& out);

  /// Counts a message the core refused before it reached the channel.
  void count_rejected(RadioSendStatus why) {
    if (why == RadioSendStatus::kTooLarge) ++stats_.rejected_too_large;
    if (why == RadioSendStatus::kTooSoon) ++stats_.rejected_too_soon;
  }
  const RadioStats& stats() const { return stats_; }
  bool link_up(double t);
  RadioChannel(const RadioChannel& other);
  RadioChannel& operator=(const RadioChannel& other);
  RadioChannel(RadioChannel&&) = default;
  RadioChannel& operator=(RadioChannel&&) = default;

  /// The state of `other` with only the payloads that can still be read:
  /// those of undelivered messages and of `delivered` (the percepts'
  /// messages `other` handed out this cycle). What a snapshot needs; the
  /// other slots' bytes are never read again before a send overwrites them.
  void assign_live(const RadioChannel& other, std::span<const std::vector<RadioMessage>* const> delivered);
  static RadioChannel live_copy(const RadioChannel& other,
                                std::span<const std::vector<RadioMessage>* const> delivered);
  /// Points the payloads of `messages`, delivered by `from` (a copy of this
  /// channel), at this channel's own copy of the bytes: a snapshot's percepts
  /// must not refer to the slots of the simulation they were taken from.
  void rebase(std::vector<RadioMessage>& messages, const RadioChannel& from) const {
    for (RadioMessage& m : messages) {
      if (m.payload.empty()) continue;
      m.payload = {payload_.get() + (m.payload.data() - from.payload_.get()), m.payload.size()};
    }
  }

 private:
  // Each message is stored once, in a ring of slots; inboxes hold tickets.
  // A slot is reused only after every member has sent inbox_capacity + 2
  // more messages, so a delivered payload outlives the cycle it came in.
  // a slot's bytes lie in payload_ at slot index × stride_, apart from the
  // headers, so that a snapshot copies only the bytes still to be read
  struct Slot {
    std::uint64_t ticket = ~0ULL;  // which send this slot holds now
    RadioMessage header;           // everything but the payload span
    std::uint16_t size = 0;
  };
  RadioChannel() = default;
  std::byte* bytes_of(std::size_t slot) const { return payload_.get() + slot * stride_; }
  void copy_bytes_from(const RadioChannel& other, std::size_t slot);
  struct Pending {
    double delivery_time_s;
    std::uint64_t ticket;
  };
  struct Inbox {
    RobotId owner;
    std::vector<Pending> pending;  // by delivery time; capacity fixed at construction
  };
  void advance_link(double t);

  RadioDef def_;
  std::vector<RobotId> members_;
  std::vector<Inbox> inboxes_;
  std::vector<Slot> slots_;
  std::size_t stride_ = 0;                  // bytes per slot: radio.max_payload_bytes
  std::unique_ptr<std::byte[]> payload_;   // slots_.size() × stride_, not zeroed
  std::uint64_t next_ticket_ = 0;
  std::vector<std::uint32_t> next_sequence_;  // per member
  Rng rng_;
  double up_mean_s_ = 0.0;  // mean up time, s; infinite when there are no outages
  double drop_p_ = 0.0;     // independent per-receiver drop probability
  bool always_up_ = true;
  bool always_down_ = false;
  bool up_ = true;
  double next_toggle_s_ = 0.0;  // sim time the link changes state next
  RadioStats stats_;
};

}  // namespace midsize::sim::detail
