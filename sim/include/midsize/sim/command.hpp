#pragma once
/// A robot's motor command for one control cycle, and what became of it.

#include <cstddef>
#include <span>
#include <string_view>

namespace midsize::sim {

/// What a robot's controller sends each cycle.
struct Command {
  double v_mps = 0.0;           // forward speed set-point, robot frame, m/s
  double omega_radps = 0.0;     // turn rate set-point, counter-clockwise, rad/s
  double kick_speed_mps = 0.0;  // > 0: fire the kicker for this ball speed (relative to the robot)
  double pan_rad = 0.0;         // camera pan target relative to the heading (pan-unit types only)
  std::span<const std::byte> radio_payload;  // empty: send nothing; copied on submit
};

/// What the core did with a radio payload that came with a command.
enum class RadioSendStatus : unsigned char {
  kNone,      // no payload
  kQueued,    // stamped and handed to the channel
  kTooLarge,  // payload over RadioDef::max_payload_bytes: not sent
  kTooSoon,   // less than RadioDef::min_interval_s since the robot's last message: not sent
};

/// The outcome of Simulation::submit. A rejected command leaves the robot's
/// previous command in force; a clamped one is applied within the type's limits.
struct CommandResult {
  bool accepted = true;
  bool clamped = false;
  RadioSendStatus radio = RadioSendStatus::kNone;
  std::string_view reason;  // empty when accepted unchanged; static text
};

}  // namespace midsize::sim
