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

/// One robot's link to a match, whatever carries it: TCP to midsize-server
/// (AgentSession) or a call into the simulation core in the same process
/// (server::InProcessMatch). Bots are written against this.
class Transport {
 public:
  virtual ~Transport() = default;
  /// Claims the robot (or claims it again after a disconnect); the refusal's text on failure.
  virtual std::optional<std::string> join(const AgentIdentity& who) = 0;
  virtual const v1::Welcome& welcome() const = 0;
  /// The next percept; kTimeout when none is ready within the timeout.
  virtual Received next_percept(v1::Percept& out, std::chrono::milliseconds timeout) = 0;
  virtual bool send(const v1::Command& command) = 0;
  /// True once the match said it is over (next_percept() then returns kClosed).
  virtual bool match_ended() const = 0;
  /// The latest Error the match sent this robot (refused command, rate limit,
  /// ...); after a failed join, set when the match refused (unset when it was not reached).
  virtual const std::optional<v1::Error>& last_error() const = 0;
  /// Whether the match said it is alive within `within` (a percept or a
  /// Heartbeat while paused or waiting): a bot without percepts keeps its
  /// robot while this holds.
  virtual bool heard_within(std::chrono::milliseconds within) const {
    (void)within;
    return false;
  }
};

/// An agent session over TCP: join (or re-join with the token), then a
/// percept, a command, a percept, ...
class AgentSession : public Transport {
 public:
  AgentSession() = default;
  AgentSession(std::string host, std::uint16_t port) : host_(std::move(host)), port_(port) {}
  /// Joins the server given here; on refusal returns the server's Error text.
  std::optional<std::string> join(const std::string& host, std::uint16_t port,
                                  const AgentIdentity& who,
                                  std::chrono::milliseconds timeout = std::chrono::seconds(5));
  /// Joins the server given at construction (or to the last join).
  std::optional<std::string> join(const AgentIdentity& who) override {
    return join(host_, port_, who);
  }
  const v1::Welcome& welcome() const override { return welcome_; }
  /// Waits for the next percept; errors that come first are kept in last_error().
  Received next_percept(v1::Percept& out, std::chrono::milliseconds timeout) override;
  bool send(const v1::Command& command) override;
  const std::optional<v1::Error>& last_error() const override { return last_error_; }
  bool match_ended() const override { return match_ended_; }
  bool heard_within(std::chrono::milliseconds within) const override {
    return std::chrono::steady_clock::now() - last_heard_ <= within;
  }
  /// The latest Heartbeat (why no percept comes), if one came.
  const std::optional<v1::Heartbeat>& last_heartbeat() const { return last_heartbeat_; }
  Connection& connection() { return conn_; }

 private:
  std::string host_ = "127.0.0.1";
  std::uint16_t port_ = 0;
  Connection conn_;
  v1::Welcome welcome_;
  std::optional<v1::Error> last_error_;
  std::optional<v1::Heartbeat> last_heartbeat_;
  std::chrono::steady_clock::time_point last_heard_{};
  bool match_ended_ = false;
};

}  // namespace midsize::client
