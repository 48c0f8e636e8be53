#pragma once
// Joining a server in a role other than an agent's (observer, control,
// referee), as scenario tests do again and again.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "midsize/client/connection.hpp"

namespace midsize::test {

/// Connects, says Hello in `role` with `token`, and waits for the Welcome;
/// nothing when the server refused or did not answer within 5 s.
inline std::optional<v1::Welcome> join_role(client::Connection& c, std::uint16_t port,
                                            v1::Role role, const std::string& token = "",
                                            const std::string& host = "127.0.0.1") {
  if (c.connect(host, port)) return std::nullopt;
  v1::Envelope e;
  e.mutable_hello()->set_protocol_version(1);
  e.mutable_hello()->set_role(role);
  e.mutable_hello()->set_token(token);
  c.send(e);
  v1::Envelope reply;
  if (c.receive(reply, std::chrono::seconds(5)) != client::Received::kEnvelope ||
      !reply.has_welcome()) {
    return std::nullopt;
  }
  return reply.welcome();
}

}  // namespace midsize::test
