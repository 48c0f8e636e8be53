// Fuzz target: a teammate's radio payload is any bytes. The bot must ignore
// what it cannot believe and, whatever it believes, answer with finite
// set-points (the payload reaches the inbox, the belief and the coordination).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "agent_fixtures.hpp"
#include "midsize/agents/agilo.hpp"
#include "midsize/agents/bot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  namespace ag = midsize::agents;
  static const midsize::v1::Welcome w = midsize::test::four_agilo_welcome(2);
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
