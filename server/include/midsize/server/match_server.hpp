#pragma once
/// The networked match server: runs one match of the simulation core and
/// serves agents (one robot each), observers and a control role over TCP,
/// framed Protobuf (proto/midsize/v1/midsize.proto, docs/protocol.md).
///
/// Concurrency: everything runs on the one thread that runs the
/// io_context, which owns the world state; socket handlers only queue
/// inputs, and each session has one bounded outgoing queue.

#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "midsize/groundtruth/frame.hpp"
#include "midsize/net/ports.hpp"
#include "midsize/sim/match_model.hpp"

namespace midsize::server {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";  // loopback unless asked otherwise
  std::uint16_t port = net::kDefaultServerPort;  // 0: the system picks a free one
  /// Called every `progress_every_s` wall seconds until the match ends with
  /// the sim time and the planned end (two halves and the break), s; may be empty.
  std::function<void(double sim_s, double end_s)> progress;
  double progress_every_s = 1.0;
  sim::MatchMode mode = sim::MatchMode::kSync;
  double speed = 1.0;                     // realtime speed factor, 0.1 .. 100
  std::optional<double> join_timeout_s;   // wall seconds; unset: wait for every robot
  std::optional<double> cycle_timeout_s;  // sync: wall seconds; unset: wait for ever
  int max_missed_cycles = 20;             // then the robot is marked inactive and stops
  /// Connections per role. Agents need none of these: each robot has its own
  /// slot (a robot is claimed by one live session), so observers and silent
  /// sockets can never lock a team out.
  int max_connections = 64;          // observer, control and referee sessions together
  int max_pending = 16;              // connections that have not yet sent their Hello
  double hello_timeout_s = 5.0;      // wall seconds a connection has to send its Hello
  int max_connections_per_address = 16;  // beyond loopback: sessions of one remote address
  double heartbeat_interval_s = 1.0;     // an agent without a percept this long hears a Heartbeat
  int max_frames_per_cycle = 8;                  // per connection; extras are dropped and counted
  std::size_t max_queue_bytes = 4u << 20;        // outgoing bytes a session may have queued
  int socket_send_buffer_bytes = 256 * 1024;     // kernel send buffer per session, bounded too
  std::string team_tokens[2];                    // "": generated at start
  std::string control_token;                     // "": generated at start
  std::string referee_token;                     // manual referee role; "": generated at start
  bool refbox = true;                            // open the RefBox 2020 port of each team
  std::optional<std::uint16_t> refbox_ports[2];  // unset: the match file's (0: any free port)
  bool stop_at_end = true;                       // stop the io_context when the match ends
  bool record = true;                            // record the match (docs/recording.md)
  std::string record_dir = "matches";            // where logs go, relative to the working directory
  /// When the log cannot be written (disk full, I/O error): the match goes on
  /// unrecorded, or ends at once. Either way it is said at once (stderr, a
  /// RECORD_ERROR event), the log is named …_incomplete.mslog and the server exits 1.
  enum class OnRecordError { kContinue, kStop } on_record_error = OnRecordError::kContinue;
  /// Ground-truth cameras (docs/groundtruth.md): auto runs them in realtime
  /// matches and when the match file sets groundtruth.live; on and off force it.
  enum class GroundTruth { kAuto, kOn, kOff } groundtruth = GroundTruth::kAuto;
  /// Where the ground truth goes as SSL-Vision datagrams; unset: nowhere.
  std::optional<groundtruth::SslVisionTarget> ssl_vision = groundtruth::SslVisionTarget{};
  /// The web monitor (docs/monitor.md): the page and its WebSocket on its own port.
  bool http = true;
  std::uint16_t http_port = net::kDefaultMonitorPort;  // 0: a free one
  bool http_port_required = false;   // asked for by name: a busy port fails the start (else a warning)
  bool http_port_fallback = false;   // a busy port: take a free one instead (a warning)
  std::string http_bind_address;     // "": the match's bind address
  int wait_for_viewers = 0;          // > 0: the match starts once this many pages watch too
};

/// What the server did, for the end-of-match summary and tests.
struct ServerStats {
  std::uint64_t cycles = 0;
  std::uint64_t connections = 0;
  std::uint64_t frames_in = 0;
  std::uint64_t frames_dropped_rate = 0;
  std::uint64_t client_errors = 0;
  std::uint64_t cycle_timeouts = 0;
  std::uint64_t refbox_worldstates_accepted = 0;
  std::uint64_t refbox_worldstates_refused = 0;
  std::uint64_t groundtruth_frames = 0;   // camera cycles rendered and detected
  std::uint64_t groundtruth_dropped = 0;  // realtime: frames the camera worker fell behind on
  std::uint64_t ssl_vision_datagrams = 0;
  /// Why a second run with the same seed and bots could differ: one line
  /// per reason, "cycle N: what happened" (also NOT_REPRODUCIBLE events in the log).
  std::vector<std::string> not_reproducible;
  bool reproducible() const { return not_reproducible.empty(); }
  std::optional<std::string> record_error;  // why the log could not be written, if it could not
  double running_wall_s = 0.0;  // wall time from the match's start to its end
  // timing samples for the benchmark (the first kMaxSamples of each)
  static constexpr std::size_t kMaxSamples = 1u << 20;
  std::vector<double> percept_to_command_us;  // percept handed to the socket -> its command read
  std::vector<double> realtime_lateness_ms;   // |last percept of cycle k written - (t0 + k cycle)|
};

class MatchServer {
 public:
  /// The model must outlive the server.
  MatchServer(boost::asio::io_context& io, const sim::MatchModel& model, ServerOptions options);
  ~MatchServer();
  MatchServer(const MatchServer&) = delete;
  MatchServer& operator=(const MatchServer&) = delete;

  /// Binds and listens; returns an error message on failure.
  std::optional<std::string> listen();
  std::uint16_t port() const;
  /// The RefBox port of a team (0 when it is not open).
  std::uint16_t refbox_port(int team) const;
  const ServerOptions& options() const;  // with generated tokens filled in
  /// Ends the match cleanly: final events go out, sessions close.
  void stop();
  const ServerStats& stats() const;
  /// Score line and counters for the end-of-match summary.
  std::string summary() const;
  /// The match log: where it is being written, or its final name once the match ended; "" without.
  std::string record_path() const;
  /// The web monitor's address, "http://127.0.0.1:PORT/"; "" when it does not run.
  std::string monitor_url() const;
  /// Whether the ground-truth cameras run in this match.
  bool groundtruth_live() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace midsize::server
