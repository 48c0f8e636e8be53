#pragma once
/// `midsize-replay play`: serves a recording on the observer protocol
/// (docs/protocol.md) as if the match were live — a Welcome with the
/// recorded match, then every recorded WorldFrame and MatchEvent at the
/// chosen speed. A control session (the player's control token) may pause,
/// resume, step, change the speed and seek; nothing can change the world.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "midsize/net/ports.hpp"
#include "midsize/wire/log.hpp"

namespace midsize::replay {

struct PlayerOptions {
  std::string bind_address = "127.0.0.1";  // loopback unless asked
  std::uint16_t port = 0;                  // 0: the kernel picks one (the ready line says it)
  double speed = 1.0;                      // 0.1 .. 100 × sim time
  double from_s = 0.0;                     // sim time to start at
  std::string control_token;               // "": generated
  bool hold_at_end = false;                // keep serving (paused) after the last frame
  /// Start paused at from_s: the first observer (a session or a monitor
  /// page) starts the play, unless a control session takes charge first.
  bool start_paused = false;
  std::size_t max_sessions = 16;
  std::size_t max_queue_bytes = 4u << 20;  // per session: a slower reader is dropped
  /// The web monitor (docs/monitor.md): the page on its own port, with seek and speed.
  bool http = true;
  std::uint16_t http_port = net::kDefaultReplayMonitorPort;  // 0: a free one
  bool http_port_required = false;   // asked for by name: a busy port fails listen()
  std::string http_bind_address;     // "": that of bind_address
};

struct PlayerStats {
  std::uint64_t frames_sent = 0;  // world frames handed to sessions
  std::uint64_t sessions = 0;     // accepted in all
  std::uint64_t refused = 0;      // sessions refused (bad hello, token, full)
};

class Player {
 public:
  /// Indexes the recording (kept in memory); throws std::runtime_error
  /// naming the problem when it holds no world record or a bad option.
  Player(wire::LogReader log, PlayerOptions options);
  ~Player();
  Player(const Player&) = delete;
  Player& operator=(const Player&) = delete;

  /// Binds the port; the bound port, or throws std::runtime_error.
  std::uint16_t listen();
  const std::string& control_token() const;
  /// The web monitor's address once listening; "" when it does not run.
  std::string monitor_url() const;
  /// Serves until the recording has been played out (or, with hold_at_end,
  /// until stop()); returns the statistics.
  PlayerStats run();
  /// From any thread: ends run() soon.
  void stop();
  /// What reading the recording found (records, damage), for people.
  std::string read_summary() const;

  /// The recorded sim time span (first and last world record).
  double first_time_s() const;
  double last_time_s() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace midsize::replay
