// Fuzz target: a teammate's radio payload is any bytes. The bot must ignore
// what it cannot believe and, whatever it believes, answer with finite
// set-points (the payload reaches the inbox, the belief and the coordination).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "midsize/agents/agilo.hpp"
#include "midsize/agents/bot.hpp"

namespace {

midsize::v1::Welcome welcome() {
  midsize::v1::Welcome w;
  w.set_team(0);
  w.set_number(2);
  auto& m = *w.mutable_match();
  m.set_cycle_s(0.05);
  m.set_ball_radius_m(0.11);
  m.mutable_field()->set_length_m(10.4);
  m.mutable_field()->set_width_m(6.4);
  m.mutable_field()->set_goal_width_m(2.0);
  m.mutable_field()->set_penalty_area_depth_m(1.5);
  m.mutable_field()->set_penalty_area_width_m(5.0);
  auto& t = *m.add_robot_types();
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
    auto& r = *m.add_robots();
    r.set_team(0);
    r.set_number(n);
    r.set_type("agilo");
  }
  return w;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  namespace ag = midsize::agents;
  static const midsize::v1::Welcome w = welcome();
  ag::Bot bot(w, [](const ag::Roster& r) { return ag::agilo::make_brain(r); });
  for (int cycle = 0; cycle < 3; ++cycle) {
    midsize::v1::Percept p;
    p.set_sim_time_s(1.0 + 0.05 * cycle);
    p.set_observed_time_s(p.sim_time_s() - 0.06);
    p.set_cycle(20 + cycle);
    p.mutable_referee()->set_state(midsize::v1::GAME_STATE_RUNNING);
    p.mutable_referee()->set_phase(midsize::v1::MATCH_PHASE_FIRST_HALF);
    p.mutable_referee()->set_play(midsize::v1::PLAY_STATE_RUNNING);
    auto& m = *p.add_radio();
    m.set_sender_number(data[0] % 5);  // the first byte picks the sender (0..4)
    m.set_sequence(static_cast<std::uint32_t>(cycle));
    m.set_send_time_s(p.sim_time_s() - 0.03);
    m.set_payload(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
    const midsize::v1::Command c = bot.step(p);
    if (!std::isfinite(c.v_mps()) || !std::isfinite(c.omega_radps()) ||
        !std::isfinite(c.kick_speed_mps()))
      __builtin_trap();
  }
  return 0;
}
