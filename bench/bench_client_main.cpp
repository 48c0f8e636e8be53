// midsize-bench-client: a benchmark agent. Joins one robot and answers every
// percept at once with a small command, until the server closes.

#include <CLI/CLI.hpp>
#include <iostream>

#include "midsize/client/connection.hpp"

int main(int argc, char** argv) {
  CLI::App app{"midsize-bench-client: answer every percept at once"};
  std::string host = "127.0.0.1", team, token;
  std::uint16_t port = 0;
  std::uint32_t number = 0;
  app.add_option("--host", host);
  app.add_option("--port", port)->required();
  app.add_option("--team", team)->required();
  app.add_option("--number", number)->required();
  app.add_option("--token", token)->required();
  CLI11_PARSE(app, argc, argv);

  midsize::client::AgentSession session;
  if (auto err = session.join(host, port, {team, number, token, "bench", ""})) {
    std::cerr << "midsize-bench-client: " << *err << "\n";
    return 1;
  }
  midsize::v1::Percept p;
  midsize::v1::Command c;
  // turning on the spot: every percept changes, and no two robots collide, so
  // the run measures the protocol, not contact solving (the sim suite does that)
  c.set_omega_radps(0.5);
  while (session.next_percept(p, std::chrono::seconds(30)) ==
         midsize::client::Received::kEnvelope) {
    c.set_cycle(p.cycle());
    if (!session.send(c)) break;
  }
  return 0;
}
