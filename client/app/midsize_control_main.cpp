// midsize-control: the control role's requests from a script — the same the
// web monitor's page sends with the control token (docs/monitor.md).
//   midsize-control --server HOST:PORT --token T pause|resume|step [N]|speed X|
//                   seek T|place-ball X Y|place-robot TEAM N X Y DEG
// Exit codes: 0 done, 1 refused (the reply says why), 2 bad usage or a
// refused token, 3 the server cannot be reached.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "midsize/cli/cli.hpp"
#include "midsize/client/connection.hpp"

namespace v1 = midsize::v1;

namespace {

constexpr auto kWait = std::chrono::seconds(5);

/// A team by name or as 0/1, in the match the Welcome described.
std::optional<std::uint32_t> team_of(const v1::MatchInfo& match, const std::string& text) {
  if (text == "0" || text == "1") return static_cast<std::uint32_t>(text[0] - '0');
  for (int t = 0; t < match.teams_size(); ++t) {
    if (match.teams(t).name() == text) return static_cast<std::uint32_t>(t);
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"midsize-control: pause, step, resume, speed, seek, place the ball or a robot"};
  midsize::cli::follow_convention(app, "midsize-control");
  app.require_subcommand(1);
  midsize::cli::ServerAddress server;
  std::string token;
  midsize::cli::add_server_option(app, server, "the match server (or replay player)");
  app.add_option("--token", token, "the control token (the server's ready line names it)")
      ->required();
  v1::ControlRequest req;
  app.add_subcommand("pause", "pause the match (or the replay)")->callback([&] { req.set_pause(true); });
  app.add_subcommand("resume", "resume it")->callback([&] { req.set_resume(true); });
  std::uint32_t cycles = 1;
  auto* step = app.add_subcommand("step", "while paused: advance N cycles");
  step->add_option("cycles", cycles, "cycles, 1 .. 100000")->check(CLI::Range(1, 100000))->capture_default_str();
  step->callback([&] { req.set_step_cycles(cycles); });
  double speed = 1.0;
  auto* speed_cmd = app.add_subcommand("speed", "realtime speed factor, 0.1 .. 100");
  speed_cmd->add_option("factor", speed, "× real time")->required()->check(CLI::Range(0.1, 100.0));
  speed_cmd->callback([&] { req.set_speed(speed); });
  double seek = 0.0;
  auto* seek_cmd = app.add_subcommand("seek", "replays: jump to a sim time");
  seek_cmd->add_option("time", seek, "sim seconds")->required();
  seek_cmd->callback([&] { req.set_seek_s(seek); });
  double ball_x = 0, ball_y = 0;
  auto* ball = app.add_subcommand("place-ball", "put the ball at X Y (m, field frame), at rest");
  ball->add_option("x", ball_x, "m")->required();
  ball->add_option("y", ball_y, "m")->required();
  ball->callback([&] {
    req.mutable_place_ball()->mutable_position()->set_x(ball_x);
    req.mutable_place_ball()->mutable_position()->set_y(ball_y);
  });
  std::string team;
  std::uint32_t number = 0;
  double robot_x = 0, robot_y = 0, robot_deg = 0;
  auto* robot = app.add_subcommand("place-robot", "put a robot at X Y (m) facing DEG (degrees)");
  robot->add_option("team", team, "team name, or 0 or 1")->required();
  robot->add_option("number", number, "player number")->required();
  robot->add_option("x", robot_x, "m")->required();
  robot->add_option("y", robot_y, "m")->required();
  robot->add_option("deg", robot_deg, "heading, degrees")->required();
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;
  midsize::client::Connection conn;
  if (auto err = conn.connect(server.host, server.port)) {
    std::cerr << "midsize-control: cannot reach " << server.text() << ": " << *err << "\n";
    return 3;
  }
  v1::Envelope hello;
  hello.mutable_hello()->set_protocol_version(1);
  hello.mutable_hello()->set_role(v1::ROLE_CONTROL);
  hello.mutable_hello()->set_token(token);
  hello.mutable_hello()->set_client_name("midsize-control");
  conn.send(hello);
  v1::Envelope in;
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  auto next = [&]() -> midsize::client::Received {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return midsize::client::Received::kTimeout;
    return conn.receive(in, left);
  };
  for (;;) {  // the Welcome, or the refusal of the token
    const auto got = next();
    if (got != midsize::client::Received::kEnvelope) {
      std::cerr << "midsize-control: " << server.text() << " did not welcome the control role\n";
      return 3;
    }
    if (in.has_error()) {
      std::cerr << "midsize-control: refused: " << in.error().message() << "\n";
      return 2;
    }
    if (in.has_welcome()) break;
  }
  if (robot->parsed()) {
    const std::optional<std::uint32_t> t = team_of(in.welcome().match(), team);
    if (!t) {
      std::cerr << "midsize-control: no team '" << team << "' in this match\n";
      return 2;
    }
    v1::RobotStateMsg* r = req.mutable_place_robot();
    r->set_team(*t);
    r->set_number(number);
    r->mutable_pose()->set_x(robot_x);
    r->mutable_pose()->set_y(robot_y);
    r->mutable_pose()->set_theta(robot_deg * M_PI / 180.0);
  }
  v1::Envelope request;
  *request.mutable_control() = req;
  conn.send(request);
  for (;;) {  // world frames and events pass by; the answer is a reply or an error
    const auto got = next();
    if (got != midsize::client::Received::kEnvelope) {
      std::cerr << "midsize-control: no answer from " << server.text() << " within "
                << kWait.count() << " s\n";
      return 1;
    }
    if (in.has_control_reply()) {
      std::printf("midsize-control: %s\n", in.control_reply().message().c_str());
      return in.control_reply().ok() ? 0 : 1;
    }
    if (in.has_error()) {
      std::cerr << "midsize-control: refused: " << in.error().message() << "\n";
      return 1;
    }
  }
}
