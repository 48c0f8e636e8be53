// midsize-referee: gives one manual referee command to a running
// midsize-server, with the referee token, and prints the server's answer.
//
//   midsize-referee --server 127.0.0.1:28700 --token T STOP
//   midsize-referee --server 127.0.0.1:28700 --token T KICKOFF --team AGILO
//
// Exit status: 0 given, 1 refused by the server (the reason is printed),
// 2 no answer (cannot connect, bad arguments).

#include <CLI/CLI.hpp>
#include <iostream>

#include "midsize/client/connection.hpp"
#include "midsize/proto/frame.hpp"
#include "midsize/referee/referee.hpp"

namespace mr = midsize::referee;
namespace v1 = midsize::v1;

int main(int argc, char** argv) {
  CLI::App app{"midsize-referee: give a referee command through midsize-server"};
  std::string server = "127.0.0.1:28700", token, command, team;
  app.add_option("--server", server, "host:port of midsize-server")->capture_default_str();
  app.add_option("--token", token, "the server's referee token (its ready line prints it)")
      ->required();
  app.add_option("--team", team, "target team: 0, 1 or a team name (commands for one team)");
  app.add_option("command", command, "RefBox command name: STOP, START, KICKOFF, ...")->required();
  CLI11_PARSE(app, argc, argv);

  const std::optional<mr::Command> cmd = mr::command_from_name(command);
  if (!cmd) {
    std::cerr << "midsize-referee: unknown command '" << command << "'\n";
    return 2;
  }
  const auto colon = server.rfind(':');
  if (colon == std::string::npos) {
    std::cerr << "midsize-referee: --server must be host:port\n";
    return 2;
  }
  int port = 0;
  try {
    port = std::stoi(server.substr(colon + 1));
  } catch (const std::exception&) {
    port = -1;
  }
  if (port <= 0 || port > 65535) {
    std::cerr << "midsize-referee: bad port in --server '" << server << "'\n";
    return 2;
  }

  midsize::client::Connection conn;
  if (auto err = conn.connect(server.substr(0, colon), static_cast<std::uint16_t>(port))) {
    std::cerr << "midsize-referee: " << *err << "\n";
    return 2;
  }
  v1::Envelope hello;
  hello.mutable_hello()->set_protocol_version(midsize::proto::kProtocolVersion);
  hello.mutable_hello()->set_role(v1::ROLE_REFEREE);
  hello.mutable_hello()->set_token(token);
  hello.mutable_hello()->set_client_name("midsize-referee");
  conn.send(hello);
  const auto timeout = std::chrono::seconds(5);
  v1::Envelope in;
  if (conn.receive(in, timeout) != midsize::client::Received::kEnvelope) {
    std::cerr << "midsize-referee: no answer to Hello\n";
    return 2;
  }
  if (in.has_error()) {
    std::cerr << "midsize-referee: " << in.error().message() << "\n";
    return 1;
  }
  const v1::MatchInfo& match = in.welcome().match();

  v1::Envelope req;
  v1::RefereeRequest* r = req.mutable_referee_request();
  r->set_command(static_cast<v1::RefereeCommand>(*cmd));
  r->set_for_both_teams(team.empty());
  if (!team.empty()) {
    int index = -1;
    for (int t = 0; t < match.teams_size(); ++t) {
      if (match.teams(t).name() == team) index = t;
    }
    if (index < 0 && (team == "0" || team == "1")) index = team[0] - '0';
    if (index < 0) {
      std::cerr << "midsize-referee: no team '" << team << "' in match '" << match.name() << "'\n";
      return 2;
    }
    r->set_team(static_cast<std::uint32_t>(index));
  }
  conn.send(req);
  for (;;) {
    if (conn.receive(in, timeout) != midsize::client::Received::kEnvelope) {
      std::cerr << "midsize-referee: no answer to " << command << "\n";
      return 2;
    }
    if (in.has_control_reply()) {
      std::cout << in.control_reply().message() << "\n";
      return 0;
    }
    if (in.has_error()) {
      std::cerr << "midsize-referee: " << in.error().message() << "\n";
      return 1;
    }
  }
}
