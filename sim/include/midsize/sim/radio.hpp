#pragma once
/// Team radio messages as a robot receives them, and per-team counters.

#include <cstddef>
#include <cstdint>
#include <span>

#include "midsize/sim/types.hpp"

namespace midsize::sim {

inline constexpr std::size_t kMaxRadioPayloadBytes = 1024;

/// One message the core delivered to a teammate. The core stamps sender and time.
struct RadioMessage {
  RobotId sender;
  int sender_number = 0;         // shirt number of the sender
  std::uint32_t sequence = 0;    // per-sender counter, from 0, counts every message sent
  double send_time_s = 0.0;      // sim time the sender submitted it
  double delivery_time_s = 0.0;  // sim time it reached the receiver
  /// The payload, stored once per team by the core; valid until the next
  /// Simulation::advance_cycle (copy it to keep it).
  std::span<const std::byte> payload;
};

/// Counters of one team's radio traffic since the match started.
struct RadioStats {
  std::uint64_t messages_sent = 0;  // accepted by the channel
  std::uint64_t bytes_sent = 0;     // payload bytes of those
  std::uint64_t deliveries = 0;     // (message, teammate) pairs that arrived
  std::uint64_t bytes_delivered = 0;
  std::uint64_t lost_in_outage = 0;      // (message, teammate) pairs lost while the link was down
  std::uint64_t lost_independent = 0;    // (message, teammate) pairs lost to independent drops
  std::uint64_t dropped_inbox_full = 0;  // deliveries discarded because an inbox overflowed
  std::uint64_t rejected_too_large = 0;
  std::uint64_t rejected_too_soon = 0;
};

}  // namespace midsize::sim
