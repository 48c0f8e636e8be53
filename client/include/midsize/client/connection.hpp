#pragma once
/// A blocking client connection to midsize-server: framed Envelopes over
/// TCP, with timeouts. Used by the bots, the benchmark clients and tests.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "midsize/v1/midsize.pb.h"

namespace midsize::client {

enum class Received {
  kEnvelope,  // `out` holds the next message
  kTimeout,   // nothing complete within the timeout
  kClosed,    // the server closed the connection
  kBadFrame,  // the server sent something that is not a frame of an Envelope
};

class Connection {
 public:
  Connection();
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Connects; an error message on failure.
  std::optional<std::string> connect(const std::string& host, std::uint16_t port);
  bool send(const v1::Envelope& envelope);
  /// Sends bytes as they are (tests of the server's framing).
  bool send_raw(std::string_view bytes);
  Received receive(v1::Envelope& out, std::chrono::milliseconds timeout);
  void close();
  bool is_open() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Who an agent is: the Hello it sends.
struct AgentIdentity {
  std::string team;
  std::uint32_t number = 0;
  std::string token;
  std::string client_name;
  std::string robot_type;  // optional; the server refuses a mismatch
};

/// An agent session: join (or re-join with the token), then a percept,
/// a command, a percept, ...
class AgentSession {
 public:
  /// Joins; on refusal returns the server's Error text.
  std::optional<std::string> join(const std::string& host, std::uint16_t port,
                                  const AgentIdentity& who,
                                  std::chrono::milliseconds timeout = std::chrono::seconds(5));
  const v1::Welcome& welcome() const { return welcome_; }
  /// Waits for the next percept; events and errors that come first are kept in last_error().
  Received next_percept(v1::Percept& out, std::chrono::milliseconds timeout);
  bool send(const v1::Command& command);
  const std::optional<v1::Error>& last_error() const { return last_error_; }
  Connection& connection() { return conn_; }

 private:
  Connection conn_;
  v1::Welcome welcome_;
  std::optional<v1::Error> last_error_;
};

}  // namespace midsize::client
