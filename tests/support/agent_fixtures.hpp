#pragma once
// A hand-made Welcome for agent tests and fuzz targets: team 0 of four AGILO
// robots (numbers 1..4, robot n starting at x = -n m) on the seed-lab field.

#include <cstdint>

#include "midsize/v1/midsize.pb.h"

namespace midsize::test {

inline v1::Welcome four_agilo_welcome(std::uint32_t number) {
  v1::Welcome w;
  w.set_team(0);
  w.set_number(number);
  v1::MatchInfo& m = *w.mutable_match();
  m.set_cycle_s(0.05);
  m.set_ball_radius_m(0.11);
  m.mutable_field()->set_length_m(10.4);
  m.mutable_field()->set_width_m(6.4);
  m.mutable_field()->set_goal_width_m(2.0);
  m.mutable_field()->set_penalty_area_depth_m(1.5);
  m.mutable_field()->set_penalty_area_width_m(5.0);
  v1::RobotTypeParams& t = *m.add_robot_types();
  t.set_name("agilo");
  t.set_length_m(0.45);
  t.set_max_speed_mps(1.6);
  t.set_max_reverse_speed_mps(0.8);
  t.set_max_accel_mps2(1.2);
  t.set_max_omega_radps(3.0);
  t.set_max_alpha_radps2(6.0);
  t.set_kick_max_speed_mps(3.5);
  t.set_fov_deg(90);
  t.set_range_m(6);
  for (std::uint32_t n = 1; n <= 4; ++n) {
    v1::RobotInfo& r = *m.add_robots();
    r.set_team(0);
    r.set_number(n);
    r.set_type("agilo");
    r.mutable_start()->set_x(-1.0 * n);
  }
  return w;
}

}  // namespace midsize::test
