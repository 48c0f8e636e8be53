// midsize-bench-client: a benchmark agent. Joins one robot and answers every
// percept at once with a small command, until the server closes. With
// --telemetry it also reports a bot's telemetry and sends a shared belief on
// the radio every other cycle, the traffic a real team makes, so recordings
// hold what the evaluation reads.

#include <cmath>
#include <iostream>

#include "midsize/cli/cli.hpp"
#include "midsize/client/connection.hpp"
#include "midsize/v1/team.pb.h"

namespace v1 = midsize::v1;

namespace {

/// A bot-like report from the percept: the percept's pose as the belief, the
/// seen ball, a time to it for each of five field players and the nearest named.
void fill_telemetry(const v1::Percept& p, std::uint32_t number, v1::Telemetry& t) {
  t.Clear();
  *t.mutable_own_pose() = p.own_pose();
  t.set_own_var_xx(0.01);
  t.set_own_var_yy(0.01);
  t.set_ball_known(p.ball_seen());
  if (p.ball_seen()) *t.mutable_ball()->mutable_position() = p.ball_position();
  const double dx = p.ball_position().x() - p.own_pose().x();
  const double dy = p.ball_position().y() - p.own_pose().y();
  const double mine = std::hypot(dx, dy) / 2.0;
  std::uint32_t best = number;
  double best_time = mine;
  for (std::uint32_t mate = 1; mate <= 5; ++mate) {
    v1::TeammateTime* tt = t.add_times();
    tt->set_number(mate);
    tt->set_time_s(mate == number ? mine : 1.0 + 0.5 * mate);
    if (tt->time_s() < best_time) {
      best_time = tt->time_s();
      best = mate;
    }
  }
  t.set_interceptor(best);
  t.set_intention(best == number ? v1::INTENTION_APPROACH_BALL : v1::INTENTION_SUPPORT);
  for (const v1::SeenRobot& o : p.opponents()) {
    v1::PointBelief* b = t.add_opponents();
    *b->mutable_position() = o.position();
  }
}

void fill_belief(const v1::Percept& p, std::uint32_t number, std::uint32_t sequence,
                 v1::SharedBelief& b) {
  auto mm = [](double m) { return static_cast<std::int32_t>(std::lround(m * 1000.0)); };
  b.Clear();
  b.set_sender(number);
  b.set_sequence(sequence);
  b.set_stamp_ms(static_cast<std::uint32_t>(std::lround(p.sim_time_s() * 1000.0)));
  b.mutable_pose()->set_x_mm(mm(p.own_pose().x()));
  b.mutable_pose()->set_y_mm(mm(p.own_pose().y()));
  b.mutable_pose()->set_theta_mrad(mm(p.own_pose().theta()));
  b.mutable_pose()->set_sigma_x_mm(100);
  b.mutable_pose()->set_sigma_y_mm(100);
  if (p.ball_seen()) {
    b.mutable_ball()->set_x_mm(mm(p.ball_position().x()));
    b.mutable_ball()->set_y_mm(mm(p.ball_position().y()));
  }
  for (int k = 0; k < p.opponents_size() && k < 4; ++k) {
    v1::RadioOpponent* o = b.add_opponents();
    o->set_x_mm(mm(p.opponents(k).position().x()));
    o->set_y_mm(mm(p.opponents(k).position().y()));
    o->set_sigma_mm(200);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"midsize-bench-client: answer every percept at once"};
  midsize::cli::follow_convention(app, "midsize-bench-client");
  midsize::cli::ServerAddress server;
  std::string team, token;
  std::uint32_t number = 0;
  bool telemetry = false;
  midsize::cli::add_server_option(app, server, "midsize-server's address")->required();
  app.add_option("--team", team, "team name as in the match file")->required();
  app.add_option("--number", number, "player number")->required()->check(CLI::Range(1, 99));
  app.add_option("--token", token, "the team's token (midsize-server's ready line)")->required();
  app.add_flag("--telemetry", telemetry, "report telemetry and talk on the radio");
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;

  midsize::client::AgentSession session;
  if (auto err = session.join(server.host, server.port, {team, number, token, "bench", ""})) {
    std::cerr << "midsize-bench-client: " << *err << "\n";
    return session.last_error() ? 2 : 3;  // refused by the server, or never reached it
  }
  v1::Percept p;
  v1::Command c;
  v1::Telemetry t;
  v1::SharedBelief belief;
  std::uint32_t sequence = 0;
  // turning on the spot: every percept changes, and no two robots collide, so
  // the run measures the protocol, not contact solving (the sim suite does that)
  c.set_omega_radps(0.5);
  while (session.next_percept(p, std::chrono::seconds(30)) ==
         midsize::client::Received::kEnvelope) {
    c.set_cycle(p.cycle());
    if (telemetry) {
      fill_telemetry(p, number, t);
      c.set_telemetry(t.SerializeAsString());
      c.clear_radio_payload();
      if (p.cycle() % 2 == 0) {
        fill_belief(p, number, ++sequence, belief);
        c.set_radio_payload(belief.SerializeAsString());
      }
    }
    if (!session.send(c)) break;
  }
  return 0;
}
