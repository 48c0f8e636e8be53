#pragma once
/// The mutable state of a running match, mirrored from the physics world
/// after every step.

#include <cstdint>
#include <optional>
#include <vector>

#include "midsize/sim/command.hpp"
#include "midsize/sim/types.hpp"

namespace midsize::sim {

struct BallState {
  Vec2 position;                    // field frame, m
  Vec2 velocity;                    // field frame, m/s
  double spin_radps = 0.0;          // about the vertical axis
  std::optional<RobotId> last_touch_robot;  // the last robot that touched it; none yet
  double last_touch_time_s = -1.0;  // sim time of that touch
  // bit r set: robot r touched the ball during the last step (derived from the
  // contacts, so not part of the hash)
  std::uint32_t touching_robots = 0;
};

struct RobotState {
  Pose2 pose;     // field frame
  Vec2 velocity;  // field frame, m/s
  double omega_radps = 0.0;
  double pan_rad = 0.0;         // camera pan relative to the heading
  double v_setpoint_mps = 0.0;  // motor set-point after the response lag
  double omega_setpoint_radps = 0.0;
  Command command;                 // command in force (validated, clamped, noise-free; no payload)
  double kick_ready_time_s = 0.0;  // sim time from which the kicker can fire
};

/// Counters a run accumulates; part of the golden hash.
struct WorldCounters {
  std::uint64_t steps_with_contact = 0;  // steps in which any two bodies touched
  std::uint64_t commands_clamped = 0;
  std::uint64_t commands_rejected = 0;
  std::uint64_t kicks = 0;
  std::uint64_t ball_touches = 0;  // contacts begun between the ball and a robot
};

struct WorldState {
  double time_s = 0.0;      // sim time, = step * physics step
  std::uint64_t step = 0;   // physics steps taken
  std::uint64_t cycle = 0;  // control cycles completed
  BallState ball;
  std::vector<RobotState> robots;  // RobotId order
  WorldCounters counters;
};

}  // namespace midsize::sim
