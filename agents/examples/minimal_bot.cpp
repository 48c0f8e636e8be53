// A minimal midsize bot: every robot of its team runs straight at the ball
// and kicks when it is close. Everything else — joining, the belief state,
// the radio, coordination, the referee's rules, telemetry — comes from
// midsize::agents. Build it against an installed midsize (find_package,
// link midsize::agents and midsize::cli; docs/bots.md) and run:
//   minimal_bot --server HOST:PORT --team TEAM --number N --token TOKEN
#include <cmath>
#include <cstdio>
#include <string>

#include "midsize/agents/bot.hpp"
#include "midsize/cli/cli.hpp"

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
  CLI::App app{"minimal_bot: every robot runs at the ball and kicks"};
  midsize::cli::follow_convention(app, "minimal_bot");
  midsize::cli::ServerAddress server;
  ag::RunOptions options;
  options.who.client_name = "minimal_bot";
  midsize::cli::add_server_option(app, server, "midsize-server's address");
  app.add_option("--team", options.who.team, "team name as in the match file")->required();
  app.add_option("--number", options.who.number, "player number")->required();
  app.add_option("--token", options.who.token, "the team's token")->required();
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;
  midsize::client::AgentSession session(server.host, server.port);
  const ag::RunResult r = ag::run(
      session, [](const ag::Roster&) { return std::make_unique<RunAtTheBall>(); }, options);
  std::fprintf(stderr, "minimal_bot: %s\n", r.message.c_str());
  return r.exit_code;
}
