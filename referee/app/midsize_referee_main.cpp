// midsize-referee: gives one manual referee command to a running
// midsize-server, with the referee token, and prints the server's answer.
//
//   midsize-referee --server 127.0.0.1:28700 --token T STOP
//   midsize-referee --server 127.0.0.1:28700 --token T KICKOFF --team AGILO
//
// Exit status: 0 given, 1 refused by the server (the reason is printed),
// 2 bad arguments or a refused token, 3 the server cannot be reached or
// does not answer.

#include <iostream>

#include "midsize/cli/cli.hpp"
#include "midsize/client/connection.hpp"
#include "midsize/proto/frame.hpp"
#include "midsize/referee/referee.hpp"

namespace mr = midsize::referee;
namespace v1 = midsize::v1;

int main(int argc, char** argv) {
  CLI::App app{"midsize-referee: give a referee command through midsize-server"};
  midsize::cli::follow_convention(app, "midsize-referee");
  midsize::cli::ServerAddress server;
  std::string token, command, team;
  midsize::cli::add_server_option(app, server, "midsize-server's address");
  app.add_option("--token", token, "the server's referee token (its ready line prints it)")
      ->required();
  app.add_option("--team", team, "target team: 0, 1 or a team name (commands for one team)");
  app.add_option("command", command, "RefBox command name: STOP, START, KICKOFF, ...")->required();
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;

  const std::optional<mr::Command> cmd = mr::command_from_name(command);
  if (!cmd) {
    std::cerr << "midsize-referee: unknown command '" << command << "'\n";
    return 2;
  }
  midsize::client::Connection conn;
  if (auto err = conn.connect(server.host, server.port)) {
    std::cerr << "midsize-referee: cannot reach " << server.text() << ": " << *err << "\n";
    return 3;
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
    std::cerr << "midsize-referee: no answer to Hello from " << server.text() << "\n";
    return 3;
  }
  if (in.has_error()) {  // the token (or the protocol version) refused: bad input
    std::cerr << "midsize-referee: " << in.error().message() << "\n";
    return 2;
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
      return 3;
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
