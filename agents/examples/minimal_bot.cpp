// A minimal midsize bot: every robot of its team runs straight at the ball
// and kicks when it is close. Everything else — joining, the belief state,
// the radio, coordination, the referee's rules, telemetry — comes from
// midsize::agents. Build it as tests/CMakeLists.txt does (link
// midsize::agents) and run: minimal_bot HOST PORT TEAM NUMBER TOKEN
#include <cmath>
#include <cstdio>
#include <string>

#include "midsize/agents/bot.hpp"

namespace ag = midsize::agents;

class RunAtTheBall : public ag::Brain {
 public:
  ag::Action act(const ag::Situation& s) override {
    if (!s.belief.ball_known()) return {0.0, 1.0, 0.0, 0.0};  // turn to look for it
    const Eigen::Vector3d me = s.belief.own_pose();           // x m, y m, heading rad
    const Eigen::Vector2d to_ball = s.belief.ball().position - me.head<2>();
    const double turn = std::remainder(std::atan2(to_ball.y(), to_ball.x()) - me.z(), 2 * M_PI);
    ag::Action a;
    a.omega_radps = 2.0 * turn;
    a.v_mps = std::abs(turn) < 0.5 ? 1.0 : 0.0;
    if (to_ball.norm() < 0.4) a.kick_speed_mps = 3.0;  // ignored while the referee forbids it
    return a;
  }
};

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: minimal_bot HOST PORT TEAM NUMBER TOKEN\n");
    return 2;
  }
  ag::RunOptions options;
  options.who = {argv[3], static_cast<std::uint32_t>(std::stoul(argv[4])), argv[5], "minimal_bot",
                 ""};
  midsize::client::AgentSession server(argv[1], static_cast<std::uint16_t>(std::stoul(argv[2])));
  const ag::RunResult r = ag::run(
      server, [](const ag::Roster&) { return std::make_unique<RunAtTheBall>(); }, options);
  std::fprintf(stderr, "minimal_bot: %s\n", r.message.c_str());
  return r.exit_code;
}
