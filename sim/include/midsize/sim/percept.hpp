#pragma once
/// What one robot perceives in one control cycle. State estimation is not
/// simulated; its inaccuracy is: every position carries a time-correlated
/// error, objects outside the camera's view or hidden behind a robot are
/// missing, and some visible ones are missed at random.

#include <array>
#include <cstdint>
#include <vector>

#include "midsize/sim/radio.hpp"
#include "midsize/sim/types.hpp"

namespace midsize::sim {

inline constexpr int kMaxRangeRays = 16;

/// Another robot as the camera reports it.
struct SeenRobot {
  Vec2 position;   // field frame, m, with error
  int number = 0;  // shirt number for teammates; 0 for opponents (not identified)
};

struct Percept {
  double time_s = 0.0;           // sim time the percept was delivered
  double observed_time_s = 0.0;  // sim time of the world it describes (time_s - sensing delay)
  std::uint64_t cycle = 0;       // control cycle number
  Pose2 own_pose;                // own pose estimate, field frame, with error
  double odometry_v_mps = 0.0;   // forward speed from odometry, with noise
  double odometry_omega_radps = 0.0;
  double camera_pan_rad = 0.0;  // pan angle relative to the heading (exact: the unit's encoder)
  bool ball_seen = false;
  Vec2 ball_position;                            // field frame, m, with error; valid when ball_seen
  std::vector<SeenRobot> teammates;              // seen teammates, by number
  std::vector<SeenRobot> opponents;              // seen opponents, nearest first
  int range_count = 0;                           // range sensor rays of the type
  std::array<double, kMaxRangeRays> ranges_m{};  // free distance from the body edge along each ray
  std::vector<RadioMessage> radio;  // team messages delivered since the previous percept
};

}  // namespace midsize::sim
